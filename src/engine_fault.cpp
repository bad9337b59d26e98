// Test-only fault injection (see Fault in engine.hpp). Compiled to nothing unless MICROBED_FAULT_INJECTION
// is defined: the release preset leaves it off, so its event loop is exactly the one without this file.
// Each fault does to one event what a bug in the engine would do, and leaves the rest of the run alone;
// the validating mode has to catch it (tests/fault_injection.cpp, tests/e2e/core_validate_faults.sh).
#ifdef MICROBED_FAULT_INJECTION
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "microbed/engine.hpp"

namespace microbed {

Fault Engine::parse_fault(const std::string& name) {
  if (name == "missed-root") return Fault::MissedRoot;
  if (name == "swapped-order") return Fault::SwappedOrder;
  if (name == "ledger") return Fault::LedgerNudge;
  if (name == "below-plate") return Fault::BelowPlate;
  if (name == "plate-dissipation") return Fault::PlateDissipation;
  if (name == "stall") return Fault::Stall;
  if (name == "none") return Fault::None;
  throw std::invalid_argument(
      fmt::format("MICROBED_FAULT '{}': unknown fault (allowed: missed-root, swapped-order, ledger, "
                  "below-plate, plate-dissipation, stall, none)",
                  name));
}

void Engine::inject_fault(Fault f, std::uint64_t at) {
  fault_ = FaultState{f, at == 0 ? 1 : at, 0, 0, 0.0, 0.0};
}

void Engine::fault_from_env() {
  const char* env = std::getenv("MICROBED_FAULT");
  if (!env || !*env) return;
  // KIND or KIND@EVENT (default: the 1000th event).
  const std::string v(env);
  const auto at = v.find('@');
  std::uint64_t n = 1000;
  if (at != std::string::npos) {
    const std::string num = v.substr(at + 1);
    char* end = nullptr;
    n = std::strtoull(num.c_str(), &end, 10);
    if (num.empty() || *end != '\0' || n == 0)
      throw std::invalid_argument(fmt::format("MICROBED_FAULT '{}': EVENT must be a positive integer", v));
  }
  inject_fault(parse_fault(v.substr(0, at)), n);
}

bool Engine::fault_skip_event(int slot, double t) {
  ++fault_.seen;
  fault_.d_plate_before = c_.d_plate;
  if (fault_.kind != Fault::MissedRoot || fault_.fired || fault_.seen < fault_.at || slot != kBase)
    return false;
  BaseProbe pr;
  if (!base_probe(t, &pr)) return false;  // a search step: no root here to miss
  // The root is due now: miss it, as a search that stepped over it would, and search on from 1e-3 cycles
  // later, when the rod is well below its base.
  sched_.set(kBase, t + 1e-3 * period_);
  fault_.fired = fault_.seen;
  fault_.fired_cycles = time_cycles();
  return true;
}

void Engine::fault_after_event() {
  if (fault_.kind == Fault::Stall && fault_.seen >= fault_.at && n_rest_ < p_.n) {
    // The clock stops: every event from now on is the base event at this instant.
    if (!fault_.fired) {
      fault_.fired = fault_.seen;
      fault_.fired_cycles = time_cycles();
    }
    sched_.set(kBase, now_);
    return;
  }
  if (fault_.fired || fault_.seen < fault_.at) return;
  const int n = p_.n;
  switch (fault_.kind) {
    case Fault::SwappedOrder:
      // The next event delivered is one from before the event just processed.
      if (n_rest_ >= n) return;  // no base event to re-key yet
      sched_.set(kBase, now_ - 1e-6 * period_);
      break;
    case Fault::LedgerNudge: {
      // A velocity change no ledger entry accounts for (predictions redone: the motion stays consistent).
      const int i = n - 1;
      if (n_rest_ > i || (i > 0 && rods_[i - 1].bond)) return;  // resting or in a cluster: wait
      const double v = vfree(i, now_);
      set_free(i, now_, zfree(i, now_), v + 0.01 * std::fabs(v) + 1e-3 * std::sqrt(g_ * kD));
      schedule_pair(i - 1);
      if (i == n_rest_) schedule_base_from(now_);
      break;
    }
    case Fault::PlateDissipation: {
      // The dissipation formula of a collision with the base off by 1 % (the trajectory is untouched).
      const double d = c_.d_plate - fault_.d_plate_before;
      if (!(d > 0)) return;  // not a dissipating collision with the base: wait
      c_.d_plate += 0.01 * d;
      break;
    }
    case Fault::BelowPlate:
      if (n_rest_ > 0) return;  // rod 0 rides the plate: wait until it flies
      set_free(0, now_, plate_z_at(now_) + 0.5 * kD - 1e-6, vfree(0, now_));
      break;
    case Fault::None:
    case Fault::MissedRoot:  // acts in the root search, not after an event
    case Fault::Stall:       // handled above, before the one-shot faults
      return;
  }
  fault_.fired = fault_.seen;
  fault_.fired_cycles = time_cycles();
}

}  // namespace microbed
#endif  // MICROBED_FAULT_INJECTION
