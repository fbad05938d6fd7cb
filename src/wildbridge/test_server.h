// For the tests of this folder: a one-thread HTTP server on a real loopback
// socket that reads requests as the app does (ReadAppRequest) and answers
// with the app's reply bytes, or with whatever raw bytes a test gives.
#ifndef DOAC_WILDBRIDGE_TEST_SERVER_H_
#define DOAC_WILDBRIDGE_TEST_SERVER_H_

#include <sys/socket.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "wildbridge/http.h"
#include "wildbridge/net.h"

namespace doac::wildbridge::testing {

class TestServer {
 public:
  // `answer` returns the raw bytes to write for a request ("" : write
  // nothing and keep the connection open until the server stops).
  explicit TestServer(std::function<std::string(const AppRequest&)> answer)
      : answer_(std::move(answer)), listen_(ListenTcp("127.0.0.1", 0)) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~TestServer() {
    stop_ = true;
    thread_.join();
  }
  int port() const { return LocalPort(listen_.get()); }
  std::vector<AppRequest> requests() const {
    std::lock_guard<std::mutex> lock(mu_);
    return requests_;
  }

 private:
  void Loop() {
    std::vector<Fd> held;
    while (!stop_) {
      if (!WaitReadable(listen_.get(), 20)) continue;
      Fd c(::accept(listen_.get(), nullptr, nullptr));
      if (!c.valid()) continue;
      AppRequest req;
      if (ReadAppRequest(c.get(), stop_, &req) != AppRead::kRequest) continue;
      {
        std::lock_guard<std::mutex> lock(mu_);
        requests_.push_back(req);
      }
      const std::string out = answer_(req);
      if (out.empty()) {
        held.push_back(std::move(c));
        continue;
      }
      SendAll(c.get(), out, Monotonic() + 1);
    }
  }
  std::function<std::string(const AppRequest&)> answer_;
  Fd listen_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  std::vector<AppRequest> requests_;
  std::thread thread_;
};

}  // namespace doac::wildbridge::testing

#endif  // DOAC_WILDBRIDGE_TEST_SERVER_H_
