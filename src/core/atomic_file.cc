#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

const std::string& HostName() {
  static const std::string host = [] {
    char buf[256] = {};
    if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return std::string("host");
    std::string h = buf;
    for (char& c : h) {
      if (c == '.' || c == '/') c = '_';  // the name is parsed back by its dots
    }
    return h;
  }();
  return host;
}

std::string TempName(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + HostName() + "." + std::to_string(::getpid()) + "." +
         std::to_string(counter++);
}

bool AllDigits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// The host and pid of a temp file's name; false when it is not one.
bool ParseTempName(const std::string& name, std::string* host, long* pid) {
  const size_t tmp = name.rfind(".tmp.");
  if (tmp == std::string::npos || tmp == 0) return false;
  const std::string rest = name.substr(tmp + 5);  // [host.]pid.n
  const size_t last = rest.rfind('.');
  if (last == std::string::npos || !AllDigits(std::string_view(rest).substr(last + 1))) {
    return false;
  }
  const std::string head = rest.substr(0, last);  // [host.]pid
  const size_t dot = head.rfind('.');
  const std::string pid_text = dot == std::string::npos ? head : head.substr(dot + 1);
  if (!AllDigits(pid_text) || pid_text.size() > 9) return false;
  *host = dot == std::string::npos ? std::string() : head.substr(0, dot);
  *pid = std::stol(pid_text);
  return *pid > 0;
}

bool ProcessAlive(long pid) {
  if (pid == static_cast<long>(::getpid())) return true;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

std::string Errno() { return std::strerror(errno); }

}  // namespace

void MakeDirs(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create folder: " + ec.message());
}

void WriteFileAtomic(const std::string& path, std::string_view data) {
  const fs::path p(path);
  if (p.has_parent_path()) MakeDirs(p.parent_path().string());
  const std::string tmp = TempName(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path + ": cannot write: " + Errno());
  size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::write(fd, data.data() + off, data.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = Errno();
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error(path + ": write failed: " + why);
    }
    off += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string why = Errno();
    ::unlink(tmp.c_str());
    throw Error(path + ": flush failed: " + why);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = Errno();
    ::unlink(tmp.c_str());
    throw Error(path + ": rename failed: " + why);
  }
}

namespace {

// The whole file into `out` (a std::string or std::vector<char>): sized once
// from the file's length where it has one, so a large file (a model's
// weights) is read in one pass with no copies; streams of unknown length
// (pipes, /proc) are read in chunks.
template <typename Buffer>
Buffer ReadWhole(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  Buffer out;
  const auto size = fs::is_regular_file(path, ec) ? fs::file_size(path, ec) : 0;
  if (!ec && size > 0) {
    out.resize(size);
    in.read(out.data(), static_cast<std::streamsize>(size));
    out.resize(static_cast<size_t>(in.gcount()));
    if (in.bad()) throw Error(path + ": read failed");
    in.clear();
  }
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    out.insert(out.end(), chunk, chunk + in.gcount());
  }
  if (in.bad()) throw Error(path + ": read failed");
  return out;
}

}  // namespace

std::string ReadFile(const std::string& path) { return ReadWhole<std::string>(path); }

std::vector<char> ReadFileBytes(const std::string& path) {
  return ReadWhole<std::vector<char>>(path);
}

int RemoveStaleTemps(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  int removed = 0;
  for (auto it =
           fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code e2;
    if (!it->is_regular_file(e2)) continue;
    std::string host;
    long pid = 0;
    if (!ParseTempName(it->path().filename().string(), &host, &pid)) continue;
    if (!host.empty() && host != HostName()) continue;  // another machine's writer
    if (ProcessAlive(pid)) continue;
    if (fs::remove(it->path(), e2)) ++removed;
  }
  return removed;
}

void RefuseOverwritingInput(const std::string& out, const std::vector<std::string>& inputs,
                            const std::string& flag) {
  std::error_code ec;
  const fs::path o = fs::weakly_canonical(out, ec);
  for (const std::string& in : inputs) {
    std::error_code e1, e2;
    bool same = fs::exists(out, e1) && fs::exists(in, e2) && fs::equivalent(out, in, e1);
    if (!same && !ec) {
      const fs::path i = fs::weakly_canonical(in, e2);
      same = !e2 && i == o;
    }
    if (same) {
      throw Error(flag + " " + out + ": is the input " + in +
                  "; writing there would destroy it (choose another output path)");
    }
  }
}

LineWriter::LineWriter(const std::string& path, const std::string& header,
                       LineWriterOptions options)
    : path_(path), options_(std::move(options)) {
  const fs::path p(path);
  if (p.has_parent_path()) MakeDirs(p.parent_path().string());
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(path + ": cannot write: " + Errno());
  if (!header.empty()) WriteLine(header);
}

LineWriter::~LineWriter() { Close(); }

LineWriter::LineWriter(LineWriter&& o) noexcept
    : fd_(o.fd_),
      path_(std::move(o.path_)),
      options_(std::move(o.options_)),
      committed_(o.committed_),
      lines_(o.lines_),
      error_(std::move(o.error_)) {
  o.fd_ = -1;
}

LineWriter& LineWriter::operator=(LineWriter&& o) noexcept {
  if (this != &o) {
    Close();
    fd_ = o.fd_;
    path_ = std::move(o.path_);
    options_ = std::move(o.options_);
    committed_ = o.committed_;
    lines_ = o.lines_;
    error_ = std::move(o.error_);
    o.fd_ = -1;
  }
  return *this;
}

void LineWriter::WriteLine(std::string_view line) {
  if (!error_.empty()) throw Error(error_);
  if (fd_ < 0) throw Error(path_ + ": log is closed");
  buf_.assign(line.data(), line.size());
  buf_ += '\n';
  size_t off = 0;
  while (off < buf_.size()) {
    const ssize_t n = options_.write ? options_.write(fd_, buf_.data() + off, buf_.size() - off)
                                     : ::write(fd_, buf_.data() + off, buf_.size() - off);
    if (n > 0) {
      off += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    const std::string why = n < 0 ? Errno() : "nothing written";
    // Cut the torn line off; a device (/dev/full) cannot be truncated and
    // holds nothing to cut.
    if (off > 0 && ::ftruncate(fd_, static_cast<off_t>(committed_)) == 0) {
      ::lseek(fd_, static_cast<off_t>(committed_), SEEK_SET);
    }
    error_ = path_ + ": write failed (" + why + "); kept its " + std::to_string(lines_) +
             " complete lines and stopped";
    throw Error(error_);
  }
  committed_ += static_cast<int64_t>(buf_.size());
  ++lines_;
}

void LineWriter::Close() {
  if (fd_ < 0) return;
  ::fsync(fd_);
  ::close(fd_);
  fd_ = -1;
}

}  // namespace doac
