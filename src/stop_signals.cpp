#include "microbed/stop_signals.hpp"

#include <atomic>

namespace microbed {

namespace {
std::atomic<int> g_caught{0};
extern "C" void on_stop_signal(int sig) {
  g_caught.store(sig);
}
}  // namespace

StopSignals::StopSignals(std::initializer_list<int> signals) {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  for (int s : signals) {
    struct sigaction old {};
    if (sigaction(s, &sa, &old) == 0) old_.emplace_back(s, old);
  }
}

StopSignals::~StopSignals() {
  for (auto it = old_.rbegin(); it != old_.rend(); ++it) sigaction(it->first, &it->second, nullptr);
}

int StopSignals::caught() {
  return g_caught.load();
}
void StopSignals::clear() {
  g_caught.store(0);
}

}  // namespace microbed
