// Exact checkpoints (checkpoint.hpp): a run split at a checkpoint and resumed from it is the whole run,
// bit for bit (every observable of `run --json`, every histogram bin, the r sequence and the series, and the
// complete final state: the final checkpoints are the same bytes); bad files are refused with one line.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core_helpers.hpp"
#include "microbed/checkpoint.hpp"
#include "microbed/run.hpp"
#include "microbed/session.hpp"

using namespace microbed;

namespace {

// A short run of the paper's default column (N = 10, Γ = 10, 1e-4 g).
Params short_run(Law law) {
  Params p;
  p.law = law;
  if (law == Law::Random) testing::uniform_r_pdf(p, 0.6, 1.0);
  if (law == Law::Table) testing::vdrc_r_table(p);
  p.cycles = 120;
  p.warmup = 300;
  p.seed = 11;
  return p;
}

// Dense and weakly driven at g, where rods merge into clusters and rest on the plate (the resting stack).
Params dense_run(Contact c) {
  Params p;
  p.n = 30;
  p.gamma = 1.5;
  p.g_scale = 1;
  p.law = Law::Crc;
  p.r_c = 0.7;
  p.contact = c;
  // Contact model lasting engages above a collision rate (per rod and cycle) this column reaches.
  p.lasting_rate = 20;
  p.lasting_off_rate = 5;
  p.cycles = 6;
  p.warmup = 100;
  p.seed = 3;
  return p;
}

RunOptions keep_all() {
  RunOptions o;
  o.keep_sequence = true;
  o.keep_series = true;
  return o;
}

// `run --json` without its timing keys.
std::string json_of(const RunResult& r) {
  auto j = r.to_json();
  j.erase("wall_s");
  j.erase("collisions_per_s");
  return j.dump();
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void check_same(const RunResult& a, const RunResult& b) {
  CHECK(json_of(a) == json_of(b));
  const Measurement& x = *a.measurement;
  const Measurement& y = *b.measurement;
  CHECK(same_bits(x.r_all.counts, y.r_all.counts));
  CHECK(same_bits(x.r_pair.counts, y.r_pair.counts));
  CHECK(same_bits(x.r_plate.counts, y.r_plate.counts));
  CHECK(same_bits(x.v_hist.counts, y.v_hist.counts));
  CHECK(x.v_hist.lo == y.v_hist.lo);
  CHECK(same_bits(x.r_sequence, y.r_sequence));
  REQUIRE(x.series.size() == y.series.size());
  CHECK((x.series.empty() ||
         std::memcmp(x.series.data(), y.series.data(), x.series.size() * sizeof(SampleRow)) == 0));
}

// Every checkpoint a run takes (its bytes, and where the protocol was).
struct Taken {
  std::string bytes;
  bool measuring;
  std::uint64_t grid_index;
  double t_cycles;
};
struct Recorded {
  RunResult result;
  std::vector<Taken> taken;
};
Recorded record(const Params& p, double every) {
  Recorded rec;
  RunOptions o = keep_all();
  o.checkpoint_every = every;
  o.checkpoint = [&rec](const Session& s) {
    rec.taken.push_back({save_checkpoint(s), s.measuring(), s.grid_index(), s.engine().time_cycles()});
  };
  rec.result = run_protocol(p, o);
  return rec;
}

// Resume from checkpoint bytes (measuring `cycles` in all) to the end; also the final checkpoint's bytes.
RunResult resume(const std::string& bytes, double cycles, std::string* final_bytes = nullptr) {
  auto s = load_checkpoint(bytes, "test", [cycles](Params& q) { q.cycles = cycles; });
  RunOptions o;
  if (final_bytes) o.checkpoint = [final_bytes](const Session& x) { *final_bytes = save_checkpoint(x); };
  return continue_protocol(*s, o);
}

// The three splits: one during the warm-up, one mid-measurement, the end of the run (the last checkpoint).
std::vector<const Taken*> splits(const Recorded& rec) {
  const Taken* warm = nullptr;
  const Taken* mid = nullptr;
  for (const Taken& t : rec.taken) {
    if (!t.measuring && t.t_cycles > 0 && !warm) warm = &t;
    if (t.measuring && t.grid_index > 0 && &t != &rec.taken.back() && !mid) mid = &t;
  }
  REQUIRE(warm);
  REQUIRE(mid);
  return {warm, mid, &rec.taken.back()};
}

}  // namespace

TEST_CASE(
    "checkpoint: split during the warm-up, mid-measurement and at the end equals the whole run, every law") {
  for (Law law : kAllLaws) {
    CAPTURE(law_name(law));
    const Params p = short_run(law);
    const RunResult whole = run_protocol(p, keep_all());
    // Checkpoints only read the Session: the run that takes them is the whole run.
    const Recorded rec = record(p, 7);
    check_same(rec.result, whole);
    CHECK(whole.collisions > 500);
    std::string whole_final;
    (void)resume(rec.taken.back().bytes, p.cycles, &whole_final);
    for (const Taken* t : splits(rec)) {
      CAPTURE(t->measuring);
      CAPTURE(t->grid_index);
      CAPTURE(t->t_cycles);
      std::string final_bytes;
      const RunResult r = resume(t->bytes, p.cycles, &final_bytes);
      check_same(r, whole);
      CHECK(final_bytes == whole_final);  // the complete state at the end, byte for byte
    }
  }
}

TEST_CASE("checkpoint: a run of T1 cycles resumed for T2 more is the run of T1 + T2 cycles") {
  for (Law law : {Law::Vdrc, Law::Random}) {
    CAPTURE(law_name(law));
    Params p = short_run(law);
    p.cycles = 50;
    const Recorded first = record(p, 0);  // no periodic checkpoints: only the one at the end
    REQUIRE(first.taken.size() == 1);
    CHECK(first.taken[0].grid_index == 500);  // samples 0..499 taken, t0 + 50 not yet reached
    Params whole_p = p;
    whole_p.cycles = 120;
    const RunResult whole = run_protocol(whole_p, keep_all());
    check_same(resume(first.taken[0].bytes, 120), whole);
    // Resumed with the run's own length, it ends as the first run did.
    check_same(resume(first.taken[0].bytes, 50), first.result);
  }
}

TEST_CASE("checkpoint: with clusters and the resting stack in use (N = 30, Γ = 1.5, g, merge and lasting)") {
  for (Contact c : {Contact::Merge, Contact::Lasting}) {
    CAPTURE(contact_name(c));
    const Params p = dense_run(c);
    const RunResult whole = run_protocol(p, keep_all());
    // The case exercises what it is for: merges into clusters, rests on the plate, bounces on the stack.
    CHECK(whole.merges > 0);
    CHECK(whole.resting_events > 0);
    CHECK(whole.stack_collisions > 0);
    if (c == Contact::Lasting) CHECK(whole.lasting_engaged_fraction > 0.1);
    const Recorded rec = record(p, 0.05);
    check_same(rec.result, whole);
    std::string whole_final;
    (void)resume(rec.taken.back().bytes, p.cycles, &whole_final);
    for (const Taken* t : splits(rec)) {
      CAPTURE(t->measuring);
      CAPTURE(t->grid_index);
      std::string final_bytes;
      check_same(resume(t->bytes, p.cycles, &final_bytes), whole);
      CHECK(final_bytes == whole_final);
    }
    // At some checkpoint a cluster or the resting stack was live (a state that is more than free rods).
    bool live = false;
    for (const Taken& t : rec.taken) {
      auto s = load_checkpoint(t.bytes, "test");
      live |= s->engine().n_resting() > 0;
    }
    CHECK(live);
  }
}

TEST_CASE(
    "checkpoint: a dense column restored after every few collisions (mid-cascade, in a cluster) goes on "
    "identically") {
  // Warm-up chunks end right after a collision, often inside a cascade at one instant or a chain of
  // collisions within t_c: the TC memories, bonds and the resting stack are then all in use.
  for (Contact c : {Contact::Merge, Contact::Lasting}) {
    CAPTURE(contact_name(c));
    Params p = dense_run(c);
    p.cycles = 1;
    const auto drive = [&](bool split) {
      auto s = std::make_unique<Session>(p);
      int splits = 0;
      while (!s->warm_up(7)) {
        if (split) {
          s = load_checkpoint(save_checkpoint(*s), "chunk");
          ++splits;
        }
      }
      s->begin_measurement();
      // Then event by event (Session::step_event, the dashboard's single step), split after every third.
      for (int i = 0; i < 3000; ++i) {
        s->step_event();
        if (split && i % 3 == 0) {
          s = load_checkpoint(save_checkpoint(*s), "event");
          ++splits;
        }
      }
      if (split) CHECK(splits > 1400);
      s->advance_to(s->measure_start() + p.cycles);
      return std::make_pair(json_of(s->result(0)), save_checkpoint(*s));
    };
    const auto whole = drive(false), split = drive(true);
    CHECK(split.first == whole.first);    // the observables
    CHECK(split.second == whole.second);  // and the complete final state
  }
}

TEST_CASE(
    "checkpoint: a Session saved and restored anywhere (off the grid, on a sample) goes on identically") {
  const Params p = short_run(Law::Bizon);
  SessionOptions so;
  so.keep_sequence = so.keep_series = true;
  const auto drive = [&](bool split_off, bool split_on) {
    auto s = std::make_unique<Session>(p, so);
    while (!s->warm_up(97)) {
    }
    s->begin_measurement();
    const double t0 = s->measure_start();
    s->advance_to(t0 + 23.37);  // between two samples
    if (split_off) s = load_checkpoint(save_checkpoint(*s), "off");
    s->advance_to(t0 + 45.5);  // exactly on a sample time
    if (split_on) s = load_checkpoint(save_checkpoint(*s), "on");
    s->advance_to(t0 + 90.0);
    return std::make_pair(save_checkpoint(*s), s->result(0));
  };
  const auto a = drive(false, false);
  const auto b = drive(true, false);
  const auto c = drive(false, true);
  const auto d = drive(true, true);
  CHECK(b.first == a.first);
  CHECK(c.first == a.first);
  CHECK(d.first == a.first);
  check_same(b.second, a.second);
  check_same(d.second, a.second);
  // Save, load, save: the same bytes (nothing is lost or recomputed on the way).
  auto s = load_checkpoint(a.first, "again");
  CHECK(save_checkpoint(*s) == a.first);
}

TEST_CASE("checkpoint: corrupted, truncated, wrong-version and missing files are refused with one line") {
  Params p = short_run(Law::Crc);
  p.cycles = 10;
  const Recorded rec = record(p, 0);
  const std::string good = rec.taken.back().bytes;
  REQUIRE(good.size() > 200);
  CHECK_NOTHROW(load_checkpoint(good, "good"));
  const auto refused = [](const std::string& bytes, const std::string& want) {
    std::string msg;
    try {
      load_checkpoint(bytes, "f.ckpt");
    } catch (const CheckpointError& e) {
      msg = e.what();
    }
    CAPTURE(msg);
    CHECK(msg.find("f.ckpt: ") == 0);
    CHECK(msg.find(want) != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
  };
  // One flipped bit anywhere in the payload (a rod's position, a histogram bin, the RNG, ...).
  for (std::size_t at : {std::size_t{40}, good.size() / 2, good.size() - 10}) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    refused(bad, "checksum mismatch");
  }
  std::string crc = good;
  crc.back() = static_cast<char>(crc.back() ^ 1);
  refused(crc, "checksum mismatch");
  refused(good.substr(0, good.size() - 1), "truncated");
  refused(good.substr(0, good.size() / 2), "truncated");
  refused(good.substr(0, 15), "truncated");
  refused(good + "x", "trailing data");
  std::string version = good;
  version[8] = static_cast<char>(kCheckpointFormat + 1);  // the next format version
  refused(version, "checkpoint format version " + std::to_string(kCheckpointFormat + 1) +
                       "; this microbed reads version " + std::to_string(kCheckpointFormat));
  std::string magic = good;
  magic[0] = 'X';
  refused(magic, "not a microbed checkpoint");
  refused("", "not a microbed checkpoint");
  refused(std::string("{\"lambda\": 1}"), "not a microbed checkpoint");

  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("microbed_ckpt_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string msg;
  try {
    read_checkpoint(dir / "missing.ckpt");
  } catch (const CheckpointError& e) {
    msg = e.what();
  }
  CHECK(msg.find("missing.ckpt: no such file") != std::string::npos);
  // Written atomically and read back.
  auto s = load_checkpoint(good, "good");
  write_checkpoint(dir / "a.ckpt", *s);
  CHECK(save_checkpoint(*read_checkpoint(dir / "a.ckpt")) == good);
  fs::remove_all(dir);
}
