#pragma once
// The one way a long command stops cleanly on Ctrl-C: while a StopSignals object lives, SIGINT and
// SIGTERM (and whichever others it was given) only record the signal; the command polls caught(),
// finishes what is atomic (a sweep point, a frame, a file), and returns 128 + the signal from main.
// On destruction the previous handlers come back. Objects may nest (a sweep inside `figures`): they
// share the one flag. The handler does not restart interrupted system calls (getch() returns at once).
#include <csignal>
#include <initializer_list>
#include <vector>

namespace microbed {

class StopSignals {
 public:
  explicit StopSignals(std::initializer_list<int> signals = {SIGINT, SIGTERM});
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  // The signal caught since the last clear() (0: none).
  static int caught();
  static void clear();

 private:
  std::vector<std::pair<int, struct sigaction>> old_;
};

}  // namespace microbed
