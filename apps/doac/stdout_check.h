// Results printed to stdout are checked like files are: a full disk
// (`doac config --dump-defaults > FILE`), /dev/full or a closed stdout end
// the command with one line and a non-zero exit status, never rc 0 and a cut
// file. main() calls both for every command:
//
//   ReserveStandardStreams();            // first thing
//   ...run the command...
//   rc = FinishStdout(rc);               // last thing: flush and check
//
//   $ doac config --dump-defaults > /dev/full
//   doac: error: stdout: write failed; the output is incomplete
//   $ doac config --dump-defaults >&-
//   doac: error: stdout: closed; the output is lost
#ifndef DOAC_APPS_DOAC_STDOUT_CHECK_H_
#define DOAC_APPS_DOAC_STDOUT_CHECK_H_

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

namespace doac {

// True when doac started with stdout closed (ReserveStandardStreams).
inline bool& StdoutWasClosed() {
  static bool closed = false;
  return closed;
}

// A closed stdin, stdout or stderr (`doac ... >&-`) gets /dev/null opened in
// the mode that makes every use fail (stdout read-only: writes fail with
// EBADF, which FinishStdout reports). Without it the first file the command
// opens would become fd 1 and receive what it prints.
inline void ReserveStandardStreams() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    if (fd == 1) StdoutWasClosed() = true;
    const int got = ::open("/dev/null", fd == 0 ? O_WRONLY : O_RDONLY);
    if (got >= 0 && got != fd) {
      ::dup2(got, fd);
      ::close(got);
    }
  }
}

// Flushes stdout (std::cout shares its buffer) and returns "" when
// everything printed reached it, else the one-line reason. The write that
// failed may have been long before (stdio flushes as its buffer fills), so
// the reason is known for the final flush, a closed stdout and a full file
// system only.
inline std::string StdoutWriteError() {
  std::cout.flush();
  errno = 0;
  const bool flush_failed = std::fflush(stdout) != 0;
  int err = flush_failed ? errno : 0;
  if (!flush_failed && !std::ferror(stdout) && !std::cout.fail()) return "";
  if (StdoutWasClosed()) return "stdout: closed; the output is lost";
  struct statvfs vfs;
  if (err == 0 && ::fstatvfs(STDOUT_FILENO, &vfs) == 0 && vfs.f_blocks > 0 && vfs.f_bavail == 0) {
    err = ENOSPC;
  }
  std::string why = "stdout: write failed";
  if (err != 0) why += std::string(" (") + std::strerror(err) + ")";
  return why + "; the output is incomplete";
}

// The exit status of a command that returned `rc`: 1, with the reason on
// stderr, when its stdout lost output; a command that failed already has
// said why in its one line and keeps its status.
inline int FinishStdout(int rc) {
  const std::string err = StdoutWriteError();
  if (err.empty() || rc != 0) return rc;
  std::fprintf(stderr, "doac: error: %s\n", err.c_str());
  return 1;
}

}  // namespace doac

#endif  // DOAC_APPS_DOAC_STDOUT_CHECK_H_
