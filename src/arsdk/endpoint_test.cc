#include "arsdk/endpoint.h"

#include <gtest/gtest.h>

namespace doac::arsdk {
namespace {

// Two endpoints wired back to back through queues the test delivers (or drops).
struct Wire {
  std::vector<std::vector<uint8_t>> to_drone, to_controller;
  Endpoint controller{Role::kController, Cfg(),
                      [this](const std::vector<uint8_t>& d) { to_drone.push_back(d); }};
  Endpoint drone{Role::kDrone, Cfg(),
                 [this](const std::vector<uint8_t>& d) { to_controller.push_back(d); }};
  static EndpointConfig Cfg() {
    EndpointConfig c;
    c.ack_timeout_s = 0.1;
    c.max_retries = 2;
    c.ping_period_s = 0;
    return c;
  }
  std::vector<Message> DeliverToDrone(double now) {
    std::vector<Message> got;
    auto q = std::move(to_drone);
    to_drone.clear();
    for (const auto& d : q) {
      for (auto& m : drone.Receive(d.data(), d.size(), now)) got.push_back(std::move(m));
    }
    return got;
  }
  std::vector<Message> DeliverToController(double now) {
    std::vector<Message> got;
    auto q = std::move(to_controller);
    to_controller.clear();
    for (const auto& d : q) {
      for (auto& m : controller.Receive(d.data(), d.size(), now)) got.push_back(std::move(m));
    }
    return got;
  }
};

TEST(ArsdkEndpoint, AcknowledgedCommandIsDeliveredOnceAndAcked) {
  Wire w;
  const uint64_t t = w.controller.Send(TakeOff{}, 0.0);
  EXPECT_EQ(w.controller.State(t), SendState::kPending);
  ASSERT_EQ(w.to_drone.size(), 1u);
  EXPECT_EQ(w.to_drone[0][0], kFrameDataWithAck);
  EXPECT_EQ(w.to_drone[0][1], kBufferC2dAck);
  const auto got = w.DeliverToDrone(0.01);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<TakeOff>(got[0]));
  ASSERT_EQ(w.to_controller.size(), 1u);  // the ack
  EXPECT_EQ(w.to_controller[0][0], kFrameAck);
  EXPECT_EQ(w.to_controller[0][1], kBufferC2dAck + kAckBufferOffset);
  w.DeliverToController(0.02);
  EXPECT_EQ(w.controller.State(t), SendState::kAcknowledged);
  EXPECT_EQ(w.controller.pending(), 0u);
  w.controller.Tick(5.0);  // nothing left to resend
  EXPECT_TRUE(w.to_drone.empty());
}

TEST(ArsdkEndpoint, LostFrameIsResentWithTheSameSeqAndTheRepeatIsDropped) {
  Wire w;
  const uint64_t t = w.controller.Send(Landing{}, 0.0);
  const std::vector<uint8_t> first = w.to_drone[0];
  w.to_drone.clear();  // lost
  w.controller.Tick(0.05);
  EXPECT_TRUE(w.to_drone.empty());  // not yet due
  w.controller.Tick(0.11);
  ASSERT_EQ(w.to_drone.size(), 1u);
  EXPECT_EQ(w.to_drone[0], first);  // identical, same sequence number
  EXPECT_EQ(w.DeliverToDrone(0.12).size(), 1u);
  w.to_controller.clear();  // the ack is lost: the controller resends again
  w.controller.Tick(0.25);
  ASSERT_EQ(w.to_drone.size(), 1u);
  EXPECT_TRUE(w.DeliverToDrone(0.26).empty());  // a repeat: acked but not delivered twice
  EXPECT_EQ(w.drone.stats().duplicates, 1u);
  w.DeliverToController(0.27);
  EXPECT_EQ(w.controller.State(t), SendState::kAcknowledged);
  EXPECT_EQ(w.controller.stats().retransmits, 2u);
}

TEST(ArsdkEndpoint, GivesUpAfterMaxRetriesAndSendsTheNextCommand) {
  Wire w;
  const uint64_t a = w.controller.Send(TakeOff{}, 0.0);
  const uint64_t b = w.controller.Send(Landing{}, 0.0);
  EXPECT_EQ(w.to_drone.size(), 1u);  // one in flight per buffer
  for (double t = 0.1; t < 0.45; t += 0.1) w.controller.Tick(t + 1e-6);
  EXPECT_EQ(w.controller.State(a), SendState::kFailed);
  EXPECT_EQ(w.controller.stats().given_up, 1u);
  // 1 + 2 retries of TakeOff, then Landing went out.
  ASSERT_EQ(w.to_drone.size(), 4u);
  const auto got = w.DeliverToDrone(0.5);
  ASSERT_EQ(got.size(), 2u);  // TakeOff (the repeats dropped), then Landing
  EXPECT_TRUE(std::holds_alternative<Landing>(got[1]));
  w.DeliverToController(0.5);
  EXPECT_EQ(w.controller.State(b), SendState::kAcknowledged);
}

TEST(ArsdkEndpoint, EmergencyIsRetriedForever) {
  Wire w;
  const uint64_t t = w.controller.Send(Emergency{}, 0.0);
  for (int i = 1; i <= 50; ++i) w.controller.Tick(0.11 * i);
  EXPECT_EQ(w.controller.State(t), SendState::kPending);
  EXPECT_EQ(w.to_drone.size(), 51u);
  EXPECT_EQ(w.to_drone.back()[1], kBufferC2dEmergency);
}

TEST(ArsdkEndpoint, StreamedFramesAreBestEffortAndStaleOnesDropped) {
  Wire w;
  Pcmd p;
  p.pitch = 10;
  EXPECT_EQ(w.controller.State(w.controller.Send(p, 0)), SendState::kSent);
  p.pitch = 20;
  w.controller.Send(p, 0);
  ASSERT_EQ(w.to_drone.size(), 2u);
  EXPECT_EQ(w.to_drone[0][0], kFrameData);
  std::swap(w.to_drone[0], w.to_drone[1]);  // reordered on the way
  const auto got = w.DeliverToDrone(0);
  ASSERT_EQ(got.size(), 1u);  // the older one arrives late and is dropped
  EXPECT_EQ(std::get<Pcmd>(got[0]).pitch, 20);
  EXPECT_TRUE(w.to_controller.empty());  // no acks for best-effort frames
}

TEST(ArsdkEndpoint, DroneEventsAreAckedByTheController) {
  Wire w;
  FlyingStateChanged fs;
  fs.state = kHovering;
  const uint64_t t = w.drone.Send(fs, 0);
  SpeedChanged s;
  w.drone.Send(s, 0);
  ASSERT_EQ(w.to_controller.size(), 2u);
  EXPECT_EQ(w.to_controller[0][1], kBufferD2cEvent);
  EXPECT_EQ(w.to_controller[1][1], kBufferD2cNavdata);
  EXPECT_EQ(w.DeliverToController(0).size(), 2u);
  w.DeliverToDrone(0);
  EXPECT_EQ(w.drone.State(t), SendState::kAcknowledged);
}

TEST(ArsdkEndpoint, PingIsAnsweredAndTimesTheRoundTrip) {
  std::vector<std::vector<uint8_t>> out_a, out_b;
  EndpointConfig cfg;
  cfg.ping_period_s = 1.0;
  Endpoint a(Role::kController, cfg, [&](const std::vector<uint8_t>& d) { out_a.push_back(d); });
  Endpoint b(Role::kDrone, EndpointConfig{},
             [&](const std::vector<uint8_t>& d) { out_b.push_back(d); });
  a.Tick(10.0);
  ASSERT_EQ(out_a.size(), 1u);
  EXPECT_EQ(out_a[0][1], kBufferPing);
  EXPECT_EQ(out_a[0].size(), kHeaderSize + 8);
  b.Receive(out_a[0].data(), out_a[0].size(), 10.01);
  ASSERT_EQ(out_b.size(), 1u);
  EXPECT_EQ(out_b[0][1], kBufferPong);
  EXPECT_TRUE(std::equal(out_b[0].begin() + 7, out_b[0].end(), out_a[0].begin() + 7));
  a.Receive(out_b[0].data(), out_b[0].size(), 10.03);
  EXPECT_NEAR(a.stats().last_rtt_s, 0.03, 1e-9);
  EXPECT_EQ(a.last_receive_s(), 10.03);
  a.Tick(10.5);
  EXPECT_EQ(out_a.size(), 1u);  // next ping only after the period
}

TEST(ArsdkEndpoint, GarbageAndUnknownCommandsAreCountedAndSkipped) {
  Wire w;
  const std::vector<uint8_t> junk = {0xff, 0x00, 0x12};
  EXPECT_TRUE(w.drone.Receive(junk.data(), junk.size(), 0).empty());
  Frame f;
  f.buffer = kBufferC2dNonAck;
  f.payload = {1, 99, 0, 0};  // no such class
  std::vector<uint8_t> d = EncodeFrame(f);
  f.seq = 1;
  f.payload = EncodeCommand(TakeOff{});
  AppendFrame(f, &d);  // a good command behind the unknown one still arrives
  const auto got = w.drone.Receive(d.data(), d.size(), 0);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<TakeOff>(got[0]));
  const EndpointStats st = w.drone.stats();
  EXPECT_EQ(st.bad_frames, 1u);
  EXPECT_EQ(st.unknown_commands, 1u);
}

TEST(ArsdkEndpoint, ResetStartsANewSession) {
  Wire w;
  w.controller.Send(Pcmd{}, 0);
  w.DeliverToDrone(0);
  w.controller.Send(TakeOff{}, 0);
  w.controller.Reset();
  EXPECT_EQ(w.controller.pending(), 0u);
  w.to_drone.clear();
  w.controller.Send(Pcmd{}, 1);  // seq 0 again: the drone also resets on a new handshake
  w.drone.Reset();
  EXPECT_EQ(w.DeliverToDrone(1).size(), 1u);
}

}  // namespace
}  // namespace doac::arsdk
