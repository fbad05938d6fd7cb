// WildBridge discovery on UDP (wildbridge.md §2.1): the ground station sends
// the 19 bytes DISCOVER_WILDBRIDGE to port 30000 (broadcast or unicast); the
// app answers from the same socket to the request's source address and port
// with WILDBRIDGE_HERE:<ipv4>:<droneName>, no terminator. Anything else is
// ignored.
#ifndef DOAC_WILDBRIDGE_DISCOVERY_H_
#define DOAC_WILDBRIDGE_DISCOVERY_H_

#include <string>

namespace doac::wildbridge {

constexpr const char* kDiscoverRequest = "DISCOVER_WILDBRIDGE";
constexpr const char* kDiscoverReplyPrefix = "WILDBRIDGE_HERE:";
constexpr int kDiscoveryPort = 30000;
constexpr int kHttpPort = 8080;
constexpr int kTelemetryPort = 8081;

struct DiscoveryReply {
  std::string ip;          // the app's IPv4 address, as it reports it
  std::string drone_name;  // may itself contain ':' (the app does not escape it)
  std::string from_host;   // where the datagram came from
};

// "WILDBRIDGE_HERE:10.0.0.5:drone_1" -> ip, name. False, with *err, for
// anything else (the name is everything after the second ':').
bool ParseDiscoveryReply(const std::string& payload, DiscoveryReply* r, std::string* err);
std::string FormatDiscoveryReply(const std::string& ip, const std::string& drone_name);
// True when a request payload is the discovery request (after trimming
// whitespace, as the app does).
bool IsDiscoverRequest(const std::string& payload);

// Sends the request to target:port (a broadcast address such as
// 255.255.255.255, or one host) and returns the first valid reply within
// `timeout_s`, resending every 0.5 s. Throws doac::Error
// ("wildbridge discovery 255.255.255.255:30000: no app answered within 3 s").
DiscoveryReply Discover(const std::string& target, int port, double timeout_s);

}  // namespace doac::wildbridge

#endif  // DOAC_WILDBRIDGE_DISCOVERY_H_
