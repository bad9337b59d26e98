// Validating-mode runs over a grid of laws, Γ and g: every invariant after every event.
#include <doctest/doctest.h>

#include "core_helpers.hpp"

using namespace microbed;

TEST_CASE("validating mode: no violation over Gamma x g x law x N") {
  int runs = 0;
  for (double gamma : {0.5, 1.2, 3.0, 10.0, 50.0})
    for (double gs : {1.0, 1e-4})
      for (Law law : kAllLaws)
        for (int n : {1, 2, 10, 30}) {
          Params p = testing::column_params(law, n, gamma, gs);
          p.validate = true;
          p.seed = 7;
          if (law == Law::Random) testing::uniform_r_pdf(p, 0.5, 1.0);
          if (law == Law::Table) testing::vdrc_r_table(p);
          CAPTURE(gamma);
          CAPTURE(gs);
          CAPTURE(law_name(law));
          CAPTURE(n);
          Engine e(p);
          // A fixed budget of events, then a few cycles of time (which must also pass the checks).
          for (int k = 0; k < 4000; ++k)
            if (e.step() == EventKind::None) break;
          CHECK_NOTHROW(e.advance_to_cycles(e.time_cycles() + 2));
          CHECK_NOTHROW(e.check_invariants());
          CHECK(e.worst_ledger_error() < 1e-9);
          ++runs;
        }
  CHECK(runs == 5 * 2 * static_cast<int>(std::size(kAllLaws)) * 4);
}

TEST_CASE("validating mode: the hard regime and the pure TC contact model") {
  for (Contact c : {Contact::Merge, Contact::Elastic}) {
    Params p = scenario::hard_regime();
    p.validate = true;
    p.contact = c;
    Engine e(p);
    for (int k = 0; k < 20000; ++k) e.step();
    CHECK_NOTHROW(e.check_invariants());
  }
}
