#include "wildbridge/discovery.h"

#include <arpa/inet.h>

#include <algorithm>

#include "core/error.h"
#include "wildbridge/net.h"

namespace doac::wildbridge {

bool ParseDiscoveryReply(const std::string& payload, DiscoveryReply* r, std::string* err) {
  const std::string prefix = kDiscoverReplyPrefix;
  if (payload.rfind(prefix, 0) != 0) {
    *err = "not a WildBridge discovery reply";
    return false;
  }
  const std::string rest = payload.substr(prefix.size());
  const size_t colon = rest.find(':');
  if (colon == std::string::npos || colon == 0) {
    *err = "discovery reply without an address";
    return false;
  }
  const std::string ip = rest.substr(0, colon);
  in_addr a;
  if (::inet_pton(AF_INET, ip.c_str(), &a) != 1) {
    *err = "discovery reply address \"" + ip.substr(0, 40) + "\" is not IPv4";
    return false;
  }
  r->ip = ip;
  r->drone_name = rest.substr(colon + 1);
  return true;
}

std::string FormatDiscoveryReply(const std::string& ip, const std::string& drone_name) {
  return std::string(kDiscoverReplyPrefix) + ip + ":" + drone_name;
}

bool IsDiscoverRequest(const std::string& payload) {
  size_t b = 0, e = payload.size();
  auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\0'; };
  while (b < e && ws(payload[b])) ++b;
  while (e > b && ws(payload[e - 1])) --e;
  return payload.compare(b, e - b, kDiscoverRequest) == 0 && e - b == 19;
}

DiscoveryReply Discover(const std::string& target, int port, double timeout_s) {
  const std::string what = "wildbridge discovery " + target + ":" + std::to_string(port);
  Fd fd = BindUdp("", 0);
  const double deadline = Monotonic() + timeout_s;
  double next_send = 0;
  std::string last_err;
  while (Monotonic() < deadline) {
    if (Monotonic() >= next_send) {
      SendTo(fd.get(), target, port, kDiscoverRequest);
      next_send = Monotonic() + 0.5;
    }
    const double wait = std::min(next_send, deadline) - Monotonic();
    std::string payload, from;
    int from_port = 0;
    if (!ReceiveFrom(fd.get(), std::max(1, static_cast<int>(wait * 1000)), &payload, &from,
                     &from_port)) {
      continue;
    }
    DiscoveryReply r;
    if (ParseDiscoveryReply(payload, &r, &last_err)) {
      r.from_host = from;
      return r;
    }
  }
  throw Error(what + ": no app answered within " + std::to_string(timeout_s).substr(0, 4) + " s" +
              (last_err.empty() ? "" : " (last datagram: " + last_err + ")"));
}

}  // namespace doac::wildbridge
