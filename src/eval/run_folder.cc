#include "eval/run_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

std::string HostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

// Opens and flocks `path`; -1 when another process holds it. Retries when
// the file was replaced between open and lock (a releasing holder unlinks
// it), so the lock is always on the file the path names.
int LockFile(const std::string& path, int how, const std::string& flag_dir) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw Error(flag_dir + ": cannot create lock file " + path + ": " + std::strerror(errno));
    if (::flock(fd, how | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd);
      if (err == EWOULDBLOCK) return -1;
      throw Error(flag_dir + ": cannot lock " + path + ": " + std::strerror(err));
    }
    struct stat a {
    }, b{};
    if (::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_ino == b.st_ino &&
        a.st_dev == b.st_dev) {
      return fd;
    }
    ::close(fd);  // replaced meanwhile: lock the new file
  }
  throw Error(flag_dir + ": cannot lock " + path + " (it keeps being replaced)");
}

void WriteOwner(int fd) {
  const std::string who = std::to_string(::getpid()) + " " + HostName() + "\n";
  if (::ftruncate(fd, 0) == 0) {
    if (::pwrite(fd, who.data(), who.size(), 0) < 0) {
      // The owner line is only for messages.
    }
  }
}

// " (pid 123 on host)" from a lock file, or "".
std::string OwnerOf(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return "";
  char buf[300] = {};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  std::string s(buf, n);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  if (s.empty()) return "";
  const size_t sp = s.find(' ');
  if (sp == std::string::npos) return " (pid " + s + ")";
  return " (pid " + s.substr(0, sp) + " on " + s.substr(sp + 1) + ")";
}

bool StatFile(const fs::path& p, int64_t* size, int64_t* mtime_ns) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return false;
  *size = static_cast<int64_t>(st.st_size);
  *mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  return true;
}

}  // namespace

RunFolder::RunFolder(RunFolderOptions opts) : opts_(std::move(opts)) {
  if (opts_.dir.empty()) throw Error(opts_.flag + ": no output folder given");
  const std::string who = opts_.flag + " " + opts_.dir;
  std::error_code ec;
  if (fs::exists(opts_.dir, ec) && !fs::is_directory(opts_.dir, ec)) {
    throw Error(who + ": exists and is not a folder");
  }
  created_dir_ = !fs::exists(opts_.dir, ec);
  MakeDirs(opts_.dir);
  const bool sharded = opts_.shard_n > 1;
  const std::string split =
      "shard-" + std::to_string(opts_.shard_k) + "-of-" + std::to_string(opts_.shard_n);
  main_lock_ = (fs::path(opts_.dir) / ".doac.lock").string();
  summary_path_ =
      (fs::path(opts_.dir) / (sharded ? "summary-" + split + ".csv" : "summary.csv")).string();
  auto refuse = [&](const std::string& lock, const std::string& what) {
    const std::string owner = OwnerOf(lock);
    Release();
    throw Error(who + ": another doac process" + owner + " is writing " + what +
                "; wait for it to finish or choose another " + opts_.flag);
  };
  // Unsharded: the folder alone. Sharded: the folder shared with the other
  // shards, the shard alone.
  main_fd_ = LockFile(main_lock_, sharded ? LOCK_SH : LOCK_EX, who);
  if (main_fd_ < 0) refuse(main_lock_, "this folder");
  if (sharded) {
    shard_lock_ = (fs::path(opts_.dir) / (".doac-" + split + ".lock")).string();
    shard_fd_ = LockFile(shard_lock_, LOCK_EX, who);
    if (shard_fd_ < 0) refuse(shard_lock_, "shard " + split + " of this folder");
    WriteOwner(shard_fd_);
  } else {
    WriteOwner(main_fd_);
  }

  const int stale = RemoveStaleTemps(opts_.dir);
  if (stale > 0) {
    Log(who + ": removed " + std::to_string(stale) + " temp file" + (stale == 1 ? "" : "s") +
        " left by processes that died mid-write");
  }
  try {
    if (fs::is_regular_file(summary_path_, ec)) {
      for (const SummaryRow& r : ReadSummaryCsv(summary_path_)) rows_[r.video] = r;
    }
  } catch (const Error& e) {
    Release();
    throw Error(std::string(e.what()) + " (move it away to start the summary afresh)");
  }
}

RunFolder::~RunFolder() { Release(); }

void RunFolder::Release() {
  std::error_code ec;
  if (shard_fd_ >= 0) {
    fs::remove(shard_lock_, ec);  // held exclusively: nobody else can have it
    ::close(shard_fd_);
    shard_fd_ = -1;
  }
  if (main_fd_ >= 0) {
    // Remove the folder lock only when nobody else holds it (other shards).
    if (::flock(main_fd_, LOCK_EX | LOCK_NB) == 0) fs::remove(main_lock_, ec);
    ::close(main_fd_);
    main_fd_ = -1;
  }
  if (created_dir_ && finished_ == 0) fs::remove(opts_.dir, ec);  // only when empty
  created_dir_ = false;
}

std::string RunFolder::SourceDir(const std::string& name) const {
  return (fs::path(opts_.dir) / name).string();
}

void RunFolder::Log(const std::string& line) const {
  if (opts_.log) {
    opts_.log(line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
}

void RunFolder::BeginSource(const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  Previous p;
  const fs::path dir = SourceDir(name);
  std::error_code ec;
  p.had_record = fs::is_regular_file(dir / kSourceRowFile, ec);
  p.had_events = StatFile(dir / "events.csv", &p.events_size, &p.events_mtime_ns);
  auto it = rows_.find(name);
  if (it != rows_.end()) {
    p.had_row = true;
    p.row = it->second;
  } else if (p.had_record) {
    try {
      p.row = ReadSummaryCsv((dir / kSourceRowFile).string()).at(0);
      p.had_row = false;
    } catch (const std::exception&) {
      p.had_record = false;
    }
  }
  if (p.had_record) ForgetFinishedSource(dir.string());
  if (p.had_row) {
    rows_.erase(name);
    WriteSummaryLocked();
  }
  previous_[name] = p;
}

void RunFolder::FinishSource(const std::string& name, const SummaryRow& row) {
  MarkSourceFinished(SourceDir(name), row);
  std::lock_guard<std::mutex> lock(mu_);
  previous_.erase(name);
  rows_[row.video] = row;
  ++finished_;
  WriteSummaryLocked();
}

void RunFolder::FailSource(const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = previous_.find(name);
  if (it == previous_.end()) return;
  const Previous p = it->second;
  previous_.erase(it);
  if (!p.had_record && !p.had_row) return;
  const fs::path dir = SourceDir(name);
  int64_t size = 0, mtime = 0;
  const bool has_events = StatFile(dir / "events.csv", &size, &mtime);
  const bool untouched = has_events == p.had_events &&
                         (!has_events || (size == p.events_size && mtime == p.events_mtime_ns));
  if (!untouched) return;  // its old outputs are gone: so is its old result
  if (p.had_record) MarkSourceFinished(dir.string(), p.row);
  if (p.had_row) {
    rows_[name] = p.row;
    WriteSummaryLocked();
  }
}

int RunFolder::finished() const {
  std::lock_guard<std::mutex> lock(mu_);
  return finished_;
}

void RunFolder::WriteSummaryLocked() {
  std::vector<SummaryRow> rows;
  rows.reserve(rows_.size());
  for (const auto& [video, r] : rows_) rows.push_back(r);
  WriteSummaryCsv(summary_path_, rows);
}

}  // namespace doac
