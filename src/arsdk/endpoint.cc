#include "arsdk/endpoint.h"

#include <cmath>

namespace doac::arsdk {
namespace {
constexpr size_t kMaxTickets = 4096;
}  // namespace

Endpoint::Endpoint(Role role, const EndpointConfig& cfg, Transmit tx)
    : role_(role), cfg_(cfg), tx_(std::move(tx)) {
  for (int& s : seq_in_) s = -1;
}

bool Endpoint::Acked(uint8_t buffer) const {
  if (role_ == Role::kController) {
    return buffer == kBufferC2dAck || buffer == kBufferC2dEmergency;
  }
  return buffer == kBufferD2cEvent;
}

void Endpoint::TransmitFrame(const Frame& f) {
  if (tx_) tx_(EncodeFrame(f));
}

uint64_t Endpoint::Send(const Message& m, double now) {
  return SendPayload(MessageBuffer(m), EncodeCommand(m), now);
}

uint64_t Endpoint::SendPayload(uint8_t buffer, std::vector<uint8_t> payload, double now) {
  std::lock_guard<std::mutex> lock(mu_);
  const uint64_t ticket = next_ticket_++;
  Frame f;
  f.buffer = buffer;
  f.payload = std::move(payload);
  if (!Acked(buffer)) {
    f.type = kFrameData;
    f.seq = seq_out_[buffer]++;
    TransmitFrame(f);
    ++stats_.frames_out;
    Finish(ticket, SendState::kSent);
    return ticket;
  }
  f.type = kFrameDataWithAck;
  auto& q = queues_[buffer];
  while (q.size() >= cfg_.max_queue) {
    // The oldest waiting frame (not the one in flight) makes room.
    auto it = q.begin();
    if (it->in_flight) ++it;
    if (it == q.end()) break;
    Finish(it->ticket, SendState::kFailed);
    q.erase(it);
  }
  Outgoing o;
  o.ticket = ticket;
  o.frame = std::move(f);
  q.push_back(std::move(o));
  Finish(ticket, SendState::kPending);
  Pump(buffer, now);
  return ticket;
}

void Endpoint::Pump(uint8_t buffer, double now) {
  auto& q = queues_[buffer];
  if (q.empty() || q.front().in_flight) return;
  Outgoing& o = q.front();
  o.frame.seq = seq_out_[buffer]++;
  o.in_flight = true;
  o.sent_s = now;
  TransmitFrame(o.frame);
  ++stats_.frames_out;
}

void Endpoint::Finish(uint64_t ticket, SendState s) {
  tickets_[ticket] = s;
  while (tickets_.size() > kMaxTickets) tickets_.erase(tickets_.begin());
}

SendState Endpoint::State(uint64_t ticket) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = tickets_.find(ticket);
  return it == tickets_.end() ? SendState::kUnknown : it->second;
}

bool Endpoint::Fresh(uint8_t buffer, uint8_t seq) {
  const int last = seq_in_[buffer];
  if (last >= 0) {
    const int diff = static_cast<int8_t>(static_cast<uint8_t>(seq - last));
    if (diff <= 0 && diff >= -10) return false;
  }
  seq_in_[buffer] = seq;
  return true;
}

std::vector<Message> Endpoint::Receive(const uint8_t* data, size_t n, double now) {
  std::vector<Message> out;
  std::lock_guard<std::mutex> lock(mu_);
  ++stats_.datagrams_in;
  last_rx_s_ = now;
  SplitStats split;
  std::vector<Frame> frames = SplitDatagram(data, n, &split);
  stats_.bad_frames += split.bad_frames;
  for (Frame& f : frames) {
    ++stats_.frames_in;
    if (f.type == kFrameAck) {
      if (f.buffer < kAckBufferOffset || f.payload.size() != 1) {
        ++stats_.bad_frames;
        continue;
      }
      const uint8_t buffer = static_cast<uint8_t>(f.buffer - kAckBufferOffset);
      auto it = queues_.find(buffer);
      if (it == queues_.end() || it->second.empty()) continue;
      Outgoing& head = it->second.front();
      if (!head.in_flight || head.frame.seq != f.payload[0]) continue;  // a late repeat
      ++stats_.acks_in;
      Finish(head.ticket, SendState::kAcknowledged);
      it->second.pop_front();
      Pump(buffer, now);
      continue;
    }
    if (f.type == kFrameDataWithAck) {
      Frame ack;
      ack.type = kFrameAck;
      ack.buffer = static_cast<uint8_t>(f.buffer + kAckBufferOffset);
      ack.seq = seq_out_[ack.buffer]++;
      ack.payload = {f.seq};
      TransmitFrame(ack);
      ++stats_.acks_out;
      ++stats_.frames_out;
    }
    if (!Fresh(f.buffer, f.seq)) {
      ++stats_.duplicates;
      continue;
    }
    if (f.buffer == kBufferPing) {
      Frame pong;
      pong.type = kFrameData;
      pong.buffer = kBufferPong;
      pong.seq = seq_out_[kBufferPong]++;
      pong.payload = f.payload;
      TransmitFrame(pong);
      ++stats_.frames_out;
      continue;
    }
    if (f.buffer == kBufferPong) {
      if (!ping_payload_.empty() && f.payload == ping_payload_) {
        ++stats_.pongs_in;
        stats_.last_rtt_s = now - last_ping_s_;
      }
      continue;
    }
    if (f.type == kFrameLowLatency || f.buffer == kBufferD2cVideo) continue;  // video: not ours
    Message m;
    switch (DecodeCommand(f.payload, &m)) {
      case DecodeStatus::kOk:
        ++stats_.messages_in;
        out.push_back(std::move(m));
        break;
      case DecodeStatus::kUnknown:
        ++stats_.unknown_commands;
        break;
      case DecodeStatus::kMalformed:
        ++stats_.malformed_commands;
        break;
    }
  }
  return out;
}

void Endpoint::Tick(double now) {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [buffer, q] : queues_) {
    if (q.empty() || !q.front().in_flight) continue;
    Outgoing& o = q.front();
    if (now - o.sent_s < cfg_.ack_timeout_s) continue;
    const bool forever = role_ == Role::kController && buffer == kBufferC2dEmergency;
    if (!forever && o.retries >= cfg_.max_retries) {
      ++stats_.given_up;
      Finish(o.ticket, SendState::kFailed);
      q.pop_front();
      Pump(buffer, now);
      continue;
    }
    ++o.retries;
    o.sent_s = now;
    TransmitFrame(o.frame);  // same sequence number: the peer acks and drops the repeat
    ++stats_.retransmits;
  }
  if (cfg_.ping_period_s > 0 && now - last_ping_s_ >= cfg_.ping_period_s) {
    // libARNetwork's ping payload: a timespec as two little-endian uint32.
    const double t = std::max(0.0, now);
    const uint32_t sec = static_cast<uint32_t>(t);
    const uint32_t nsec = static_cast<uint32_t>((t - sec) * 1e9);
    Frame ping;
    ping.type = kFrameData;
    ping.buffer = kBufferPing;
    ping.seq = seq_out_[kBufferPing]++;
    for (int i = 0; i < 4; ++i) ping.payload.push_back(static_cast<uint8_t>(sec >> (8 * i)));
    for (int i = 0; i < 4; ++i) ping.payload.push_back(static_cast<uint8_t>(nsec >> (8 * i)));
    ping_payload_ = ping.payload;
    last_ping_s_ = now;
    TransmitFrame(ping);
    ++stats_.frames_out;
  }
}

void Endpoint::Reset() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [buffer, q] : queues_) {
    for (const Outgoing& o : q) Finish(o.ticket, SendState::kFailed);
  }
  queues_.clear();
  for (uint8_t& s : seq_out_) s = 0;
  for (int& s : seq_in_) s = -1;
  ping_payload_.clear();
  last_ping_s_ = -1e9;
  last_rx_s_ = -1;
}

double Endpoint::last_receive_s() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_rx_s_;
}

EndpointStats Endpoint::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

size_t Endpoint::pending() const {
  std::lock_guard<std::mutex> lock(mu_);
  size_t n = 0;
  for (const auto& [b, q] : queues_) n += q.size();
  return n;
}

}  // namespace doac::arsdk
