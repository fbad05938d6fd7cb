// Writes that never leave half a file behind: an interrupted run keeps every
// finished record intact.
//
//   WriteFileAtomic   whole files (records, summaries, images): temp + rename
//   LineWriter        append-only logs (CSV, JSON Lines): whole lines only
//   RemoveStaleTemps  the temp files of processes that died mid-write
//   RefuseOverwritingInput   an output path that is one of the inputs
#ifndef DOAC_CORE_ATOMIC_FILE_H_
#define DOAC_CORE_ATOMIC_FILE_H_

#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace doac {

// Writes `data` to `path` through a temp file in the same folder, fsync, and
// rename; readers see the old file or the whole new one. Creates parent
// folders. Throws doac::Error on failure (and removes the temp file). The temp
// file is named "<path>.tmp.<host>.<pid>.<n>" (see RemoveStaleTemps).
void WriteFileAtomic(const std::string& path, std::string_view data);

// Reads a whole file; throws doac::Error naming the path when it can't.
std::string ReadFile(const std::string& path);
// The same as bytes (for readers that take a std::vector<char>).
std::vector<char> ReadFileBytes(const std::string& path);

// Creates `dir` and its parents; throws doac::Error when it can't.
void MakeDirs(const std::string& dir);

// Removes, under `dir` (recursively), the temp files WriteFileAtomic left
// behind in processes that are gone: "<name>.tmp.<pid>.<n>" and
// "<name>.tmp.<host>.<pid>.<n>" whose pid is not running on this host.
// Temp files of live processes and of other hosts are kept. Returns how many
// were removed; a folder that does not exist has none.
int RemoveStaleTemps(const std::string& dir);

// Throws doac::Error "FLAG OUT: is the input IN; ..." when `out` names the
// same file or folder as one of `inputs` (after following links and "..").
void RefuseOverwritingInput(const std::string& out, const std::vector<std::string>& inputs,
                            const std::string& flag);

struct LineWriterOptions {
  // How bytes reach the file; returns what write(2) returns. Tests inject a
  // failing write here (a full disk); empty means ::write.
  std::function<ssize_t(int fd, const void* data, size_t size)> write;
};

// An append-only text log (CSV, JSON Lines) that holds only whole lines: each
// line goes to the OS in one write as soon as it is written, so a crash loses
// at most the line being written. When a write fails (a full disk), the file
// is cut back to its last complete line and WriteLine throws doac::Error
// "PATH: write failed (No space left on device); kept its N complete lines";
// every later WriteLine throws the same message.
class LineWriter {
 public:
  LineWriter() = default;
  // Opens (truncates) `path`, creating parent folders. `header`, when not
  // empty, is the first line.
  explicit LineWriter(const std::string& path, const std::string& header = "",
                      LineWriterOptions options = {});
  ~LineWriter();
  LineWriter(const LineWriter&) = delete;
  LineWriter& operator=(const LineWriter&) = delete;
  LineWriter(LineWriter&& o) noexcept;
  LineWriter& operator=(LineWriter&& o) noexcept;

  bool is_open() const { return fd_ >= 0; }
  // Appends one line (a '\n' is added; `line` must not hold one).
  void WriteLine(std::string_view line);
  // Complete lines in the file (the header included).
  int64_t lines() const { return lines_; }
  // fsyncs and closes; also done by the destructor.
  void Close();

 private:
  int fd_ = -1;
  std::string path_;
  LineWriterOptions options_;
  int64_t committed_ = 0;  // bytes of complete lines
  int64_t lines_ = 0;
  std::string error_;  // set once a write failed
  std::string buf_;
};

}  // namespace doac

#endif  // DOAC_CORE_ATOMIC_FILE_H_
