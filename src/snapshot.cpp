#include "microbed/snapshot.hpp"

#include <cmath>

namespace microbed {

Snapshot make_snapshot(const Engine& e, const Measurement* m) {
  Snapshot s;
  s.params = e.params();
  s.t_cycles = e.time_cycles();
  s.time_s = e.time_s();
  s.plate_z = e.plate_z();
  s.plate_v = e.plate_v();
  s.phase = e.plate_phase();
  s.n_resting = e.n_resting();
  e.state(s.z, s.v);
  s.collisions = e.counters().collisions;
  s.tc_elastic = e.counters().tc_elastic;
  const double nan = std::nan("");
  s.lambda = s.lambda_err = s.zbar = s.zbar_err = s.tau_d_f = s.mean_energy = nan;
  if (m && m->samples() > 0) {
    s.lambda = m->lambda();
    s.lambda_err = m->lambda_err();
    s.zbar = m->zbar();
    s.zbar_err = m->zbar_err();
    s.mean_energy = m->mean_energy();
    s.samples = m->samples();
    s.v_hist = m->v_hist;
    s.r_hist = m->r_all;
  }
  return s;
}

}  // namespace microbed
