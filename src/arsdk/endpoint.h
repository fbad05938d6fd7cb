// One end of an ARSDK link (libARNetwork's behaviour), without the socket:
// datagrams in through Receive(), out through the Transmit callback, time
// passed in, so tests drive it with their own clock.
//
// - Every buffer numbers its frames; a receiver drops repeats and stale
//   frames (a frame more than 10 behind is taken as the peer restarting).
// - Acknowledged buffers (controller: 11 commands, 12 emergency; drone: 126
//   events) keep one frame in flight: it is resent every `ack_timeout_s`
//   until the peer's ack (type 1, buffer + 128, payload = its sequence
//   number) comes back, `max_retries` times (the emergency buffer: forever),
//   and the next frame of that buffer waits behind it.
// - Data frames with ack are acknowledged at once, repeats included.
// - Pings (buffer 0, a timestamp) are answered with the same bytes on
//   buffer 1; our own pings measure the round trip.
// - Unknown or corrupt frames and commands are counted and skipped.
//
// Thread-safe: a receive thread and a send thread may share one Endpoint.
#ifndef DOAC_ARSDK_ENDPOINT_H_
#define DOAC_ARSDK_ENDPOINT_H_

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <vector>

#include "arsdk/messages.h"
#include "arsdk/wire.h"

namespace doac::arsdk {

// Which side of the link this is: decides the acknowledged buffers.
enum class Role { kController, kDrone };

struct EndpointConfig {
  double ack_timeout_s = 0.15;  // resend an unacknowledged frame after this long
  int max_retries = 5;          // resends before giving a frame up (emergency: unlimited)
  double ping_period_s = 1.0;   // 0: never ping
  size_t max_queue = 64;        // frames waiting per acknowledged buffer
};

struct EndpointStats {
  uint64_t datagrams_in = 0;
  uint64_t frames_in = 0;
  uint64_t frames_out = 0;  // first transmissions, acks and pongs included
  uint64_t retransmits = 0;
  uint64_t acks_in = 0;  // acks that completed one of our frames
  uint64_t acks_out = 0;
  uint64_t given_up = 0;    // acknowledged frames dropped after max_retries
  uint64_t duplicates = 0;  // repeated or stale frames dropped
  uint64_t bad_frames = 0;  // impossible frame headers
  uint64_t unknown_commands = 0;
  uint64_t malformed_commands = 0;
  uint64_t messages_in = 0;  // commands / events decoded and handed out
  uint64_t pongs_in = 0;
  double last_rtt_s = -1;  // newest ping round trip
};

enum class SendState {
  kSent,     // best-effort buffer: out, no acknowledgement expected
  kPending,  // waiting for the peer's ack
  kAcknowledged,
  kFailed,   // no ack after every retry, or pushed out of a full queue
  kUnknown,  // not a ticket this endpoint issued (or long forgotten)
};

class Endpoint {
 public:
  using Transmit = std::function<void(const std::vector<uint8_t>& datagram)>;
  Endpoint(Role role, const EndpointConfig& cfg, Transmit tx);

  // Sends `m` on its buffer (MessageBuffer). Returns a ticket for State().
  uint64_t Send(const Message& m, double now);
  // Sends a raw command payload on `buffer` (tests, relays).
  uint64_t SendPayload(uint8_t buffer, std::vector<uint8_t> payload, double now);
  SendState State(uint64_t ticket) const;

  // Handles one datagram: answers acks and pings, drops repeats, and returns
  // the messages it carried, in order. Never throws.
  std::vector<Message> Receive(const uint8_t* data, size_t n, double now);

  // Resends overdue frames, gives up exhausted ones, pings when due.
  void Tick(double now);

  // A new session (a new discovery handshake): sequence numbers restart and
  // queued frames are dropped.
  void Reset();

  // Time of the newest datagram from the peer; -1 before any.
  double last_receive_s() const;
  EndpointStats stats() const;
  // Frames waiting (in flight or queued) on acknowledged buffers.
  size_t pending() const;

 private:
  struct Outgoing {
    uint64_t ticket = 0;
    Frame frame;
    double sent_s = 0;
    int retries = 0;
    bool in_flight = false;
  };
  bool Acked(uint8_t buffer) const;
  void TransmitFrame(const Frame& f);
  void Pump(uint8_t buffer, double now);
  void Finish(uint64_t ticket, SendState s);
  bool Fresh(uint8_t buffer, uint8_t seq);

  const Role role_;
  const EndpointConfig cfg_;
  const Transmit tx_;
  mutable std::mutex mu_;
  uint64_t next_ticket_ = 1;
  uint8_t seq_out_[256] = {};
  int seq_in_[256];  // -1: nothing seen yet
  std::map<uint8_t, std::deque<Outgoing>> queues_;
  std::map<uint64_t, SendState> tickets_;
  double last_rx_s_ = -1;
  double last_ping_s_ = -1e9;
  std::vector<uint8_t> ping_payload_;
  EndpointStats stats_;
};

}  // namespace doac::arsdk

#endif  // DOAC_ARSDK_ENDPOINT_H_
