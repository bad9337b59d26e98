// Exact checkpoints: the byte format (checkpoint.hpp) and the save/load of every class whose state a run
// depends on. Nothing here is on the event loop's path; the engine's, the scheduler's and the
// measurement's members below only copy their fields.
//
// A new field in Params, Engine, Rod, Counters, Scheduler, Measurement or Session that changes as the
// column runs must be added here (and kCheckpointFormat raised); the static_asserts on the sizes of the
// plain records are tripwires for that, and tests/core_checkpoint.cpp compares split runs with whole ones.
#include "microbed/checkpoint.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "microbed/engine.hpp"
#include "microbed/io.hpp"
#include "microbed/law_table.hpp"
#include "microbed/measure.hpp"
#include "microbed/session.hpp"

namespace microbed {

namespace fs = std::filesystem;

namespace {
constexpr std::uint32_t kEndMarker = 0x21444E45;  // "END!"
constexpr std::size_t kHeaderBytes = 8 + 4 + 8;   // magic, format, payload size
constexpr std::size_t kTrailerBytes = 4;          // CRC-32

std::uint32_t crc32_of(std::string_view b) {
  uLong c = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed large buffers in pieces.
  std::size_t pos = 0;
  while (pos < b.size()) {
    const std::size_t n = std::min<std::size_t>(b.size() - pos, 1u << 30);
    c = crc32(c, reinterpret_cast<const Bytef*>(b.data() + pos), static_cast<uInt>(n));
    pos += n;
  }
  return static_cast<std::uint32_t>(c);
}

void put_hist(ckpt::Writer& w, const Histogram& h) {
  w.put(h.lo);
  w.put(h.hi);
  w.put_vec(h.counts);
  w.put(h.total);
  w.put(h.below);
  w.put(h.above);
  w.put_bool(h.growing);
  w.put<std::int32_t>(h.growth);
}

void get_hist(ckpt::Reader& r, Histogram& h) {
  h.lo = r.get<double>();
  h.hi = r.get<double>();
  r.get_vec(h.counts);
  h.total = r.get<std::uint64_t>();
  h.below = r.get<std::uint64_t>();
  h.above = r.get<std::uint64_t>();
  h.growing = r.get_bool();
  h.growth = r.get<std::int32_t>();
}
}  // namespace

// Tripwires (x86-64, libstdc++; padding can hide a small member, so not a proof): a new member of these
// classes changes their size. If it is a parameter or changes as the column runs, save and load it below
// and raise kCheckpointFormat; then update the size here. (The fault-injection build adds a member to
// Engine that is never saved: test builds only.)
#if defined(__x86_64__) && defined(__GLIBCXX__) && !defined(MICROBED_FAULT_INJECTION)
static_assert(sizeof(Params) == 368, "Params changed: update put_params/get_params");
static_assert(sizeof(Engine) == 1352, "Engine changed: update Engine::save_state/load_state");
static_assert(sizeof(Scheduler) == 176, "Scheduler changed: update Scheduler::save/load");
static_assert(sizeof(Measurement) == 1264, "Measurement changed: update Measurement::save_state/load_state");
static_assert(sizeof(Histogram) == 72 && sizeof(BatchMean) == 64,
              "Histogram/BatchMean changed: update their save/load");
static_assert(sizeof(Session) == 216 && sizeof(SessionOptions) == 16,
              "Session changed: update Session::save_state/load_state");
#endif

// ---- the byte stream -----------------------------------------------------------------------------

void ckpt::Writer::put_params(const Params& p) {
  put<std::int32_t>(p.n);
  put<std::uint8_t>(static_cast<std::uint8_t>(p.law));
  put(p.r_c);
  put(p.eps);
  put(p.v_c);
  put(p.gamma);
  put(p.g_scale);
  put(p.a0);
  put(p.cycles);
  put(p.warmup);
  put<std::int32_t>(p.samples_per_cycle);
  put<std::uint8_t>(static_cast<std::uint8_t>(p.tc_rule));
  put(p.tc);
  put(p.seed);
  put_string(p.r_pdf);
  put_vec(p.r_pdf_edges);
  put_vec(p.r_pdf_density);
  put_string(p.r_table);
  put_vec(p.r_table_v);
  put_vec(p.r_table_r);
  put_string(p.r_table_hash);
  put<std::uint8_t>(static_cast<std::uint8_t>(p.contact));
  put(p.lasting_span);
  put<std::int32_t>(p.lasting_count);
  put(p.lasting_rate);
  put(p.lasting_off_rate);
  put<std::uint8_t>(static_cast<std::uint8_t>(p.resting));
  put_bool(p.fast_math);
  put_bool(p.validate);
  put<std::int32_t>(p.r_bins);
  put<std::int32_t>(p.v_bins);
  put(p.v_range);
  put(p.max_r_sequence);
  put(p.max_wall_s);
}

Params ckpt::Reader::get_params() {
  Params p;
  p.n = get<std::int32_t>();
  p.law = get_enum<Law>(static_cast<int>(law_table().size()), "law");
  p.r_c = get<double>();
  p.eps = get<double>();
  p.v_c = get<double>();
  p.gamma = get<double>();
  p.g_scale = get<double>();
  p.a0 = get<double>();
  p.cycles = get<double>();
  p.warmup = get<double>();
  p.samples_per_cycle = get<std::int32_t>();
  p.tc_rule = get_enum<TcRule>(3, "t_c rule");
  p.tc = get<double>();
  p.seed = get<std::uint64_t>();
  p.r_pdf = get_string();
  get_vec(p.r_pdf_edges);
  get_vec(p.r_pdf_density);
  p.r_table = get_string();
  get_vec(p.r_table_v);
  get_vec(p.r_table_r);
  p.r_table_hash = get_string();
  p.contact = get_enum<Contact>(3, "contact model");
  p.lasting_span = get<double>();
  p.lasting_count = get<std::int32_t>();
  p.lasting_rate = get<double>();
  p.lasting_off_rate = get<double>();
  p.resting = get_enum<Resting>(2, "resting rule");
  p.fast_math = get_bool();
  p.validate = get_bool();
  p.r_bins = get<std::int32_t>();
  p.v_bins = get<std::int32_t>();
  p.v_range = get<double>();
  p.max_r_sequence = get<std::uint64_t>();
  p.max_wall_s = get<double>();
  return p;
}

bool ckpt::Reader::get_bool() {
  const auto x = get<std::uint8_t>();
  if (x > 1) fail("a flag that is neither 0 nor 1");
  return x == 1;
}

std::string ckpt::Reader::get_string() {
  const auto n = get<std::uint64_t>();
  if (n > b_.size() - pos_) fail("a string longer than the file");
  std::string s(b_.substr(pos_, n));
  pos_ += n;
  return s;
}

void ckpt::Reader::fail(const std::string& what) const {
  throw CheckpointError(fmt::format("malformed checkpoint ({} at byte {})", what, pos_));
}

// ---- Scheduler -------------------------------------------------------------------------------------

void Scheduler::save(ckpt::Writer& w) const {
  w.put<std::int32_t>(n_);
  w.put_bool(linear_);
  w.put_vec(time_);
  w.put_vec(store_);
  w.put_vec(arg1_);
  w.put_bool(dirty_);
  w.put<std::int32_t>(rest_idx_);
  w.put(rest_min_);
}

void Scheduler::load(ckpt::Reader& r, int slots) {
  const auto n = r.get<std::int32_t>();
  const bool linear = r.get_bool();
  if (n != std::max(slots, 1)) r.fail("scheduler slot count differs from N");
  resize(n, linear);  // the levels and their offsets follow from the slot count
  const std::size_t nt = time_.size(), ns = store_.size(), na = arg1_.size();
  r.get_vec_n(time_, nt, "scheduler keys");
  r.get_vec_n(store_, ns, "scheduler tree");
  r.get_vec_n(arg1_, na, "scheduler block minima");
  dirty_ = r.get_bool();
  rest_idx_ = r.get<std::int32_t>();
  rest_min_ = r.get<double>();
  if (rest_idx_ < 1 || rest_idx_ > std::max(n_ - 1, 1)) r.fail("scheduler cached slot");
  for (const auto a : arg1_)
    if (a >= kB0) r.fail("scheduler block minimum position");
}

// ---- Engine ----------------------------------------------------------------------------------------

// Tripwires: a new field in these records must be saved below (and the format version raised).
static_assert(sizeof(Counters) == 22 * 8, "Counters changed: update Engine::save_state/load_state");

void Engine::save_state(ckpt::Writer& w) const {
  static_assert(sizeof(Rod) == 48, "Engine::Rod changed: update Engine::save_state/load_state");
  w.put<std::uint64_t>(rods_.size());
  for (const Rod& r : rods_) {
    w.put(r.z);
    w.put(r.v);
    w.put(r.t);
    w.put(r.t_last);
    w.put(r.same);
    w.put(r.span);
    w.put(r.chain);
    w.put(r.bond);
  }
  w.put_vec(e_join_);
  w.put<std::int32_t>(n_rest_);
  w.put(rest_since_);
  sched_.save(w);
  w.put(epoch_);
  w.put(now_);
  w.put(search_steps_since_hit_);
  w.put(c_);
  w.put(e_start_);
  w.put(worst_ledger_);
  w.put(last_event_t_);
  w.put(instant_t_);
  w.put(instant_events_);
  w.put(horizon_);
  w.put_bool(lasting_on_);
  w.put(win_t0_);
  w.put(win_c0_);
  w.put<std::int32_t>(low_windows_);
  w.put(rng_.state());
  w.put_bool(allow_lookahead_);
  w.put<std::int32_t>(la_score_);
}

void Engine::load_state(ckpt::Reader& r) {
  const auto n = r.get<std::uint64_t>();
  if (n != static_cast<std::uint64_t>(p_.n)) r.fail("rod count differs from the parameters' N");
  rods_.assign(n, Rod{});
  for (Rod& q : rods_) {
    q.z = r.get<double>();
    q.v = r.get<double>();
    q.t = r.get<double>();
    q.t_last = r.get<double>();
    q.same = r.get<std::uint8_t>();
    q.span = r.get<float>();
    q.chain = r.get<std::uint8_t>();
    q.bond = r.get<std::uint8_t>();
  }
  r.get_vec_n(e_join_, n, "resting energies");
  n_rest_ = r.get<std::int32_t>();
  if (n_rest_ < 0 || n_rest_ > p_.n) r.fail("resting stack size");
  rest_since_ = r.get<double>();
  sched_.load(r, kPair0 + std::max(0, p_.n - 1));
  sched_.set_prefetch(rods_.data(), sizeof(Rod), rods_.size(), -kPair0 - 1, -kPair0 + 2);
  epoch_ = r.get<std::int64_t>();
  now_ = r.get<double>();
  search_steps_since_hit_ = r.get<std::uint32_t>();
  c_ = r.get<Counters>();
  e_start_ = r.get<double>();
  worst_ledger_ = r.get<double>();
  last_event_t_ = r.get<double>();
  instant_t_ = r.get<double>();
  instant_events_ = r.get<std::uint64_t>();
  horizon_ = r.get<double>();
  lasting_on_ = r.get_bool();
  win_t0_ = r.get<double>();
  win_c0_ = r.get<std::uint64_t>();
  low_windows_ = r.get<std::int32_t>();
  if (low_windows_ < 0) r.fail("lasting contact's quiet windows");
  rng_.set_state(r.get<std::array<std::uint64_t, 4>>());
  allow_lookahead_ = r.get_bool();
  la_score_ = r.get<std::int32_t>();
  update_lookahead();
}

// ---- Measurement -----------------------------------------------------------------------------------

void BatchMean::save(ckpt::Writer& w) const {
  w.put(n_);
  w.put(sum_);
  w.put(batch_size_);
  w.put(in_batch_);
  w.put(batch_sum_);
  w.put_vec(batches_);
}

void BatchMean::load(ckpt::Reader& r) {
  n_ = r.get<std::uint64_t>();
  sum_ = r.get<double>();
  batch_size_ = r.get<std::uint64_t>();
  in_batch_ = r.get<std::uint64_t>();
  batch_sum_ = r.get<double>();
  r.get_vec(batches_);
  if (batch_size_ == 0 || in_batch_ >= batch_size_ || batches_.size() >= 2 * kBatches) r.fail("batch means");
}

void Measurement::save_state(ckpt::Writer& w) const {
  static_assert(sizeof(SampleRow) == 6 * 8, "SampleRow changed: update Measurement::save_state/load_state");
  for (const Histogram* h : {&r_all, &r_pair, &r_plate, &v_hist}) put_hist(w, *h);
  w.put_vec(r_sequence);
  w.put_bool(r_sequence_truncated);
  w.put<std::uint64_t>(series.size());
  for (const SampleRow& s : series) {
    w.put(s.t_cycles);
    w.put(s.lambda_inst);
    w.put(s.zbar_inst);
    w.put(s.zcm_d);
    w.put(s.energy);
    w.put(s.n_resting);
  }
  w.put(n_coll);
  w.put(n_pair);
  w.put(n_plate);
  w.put(n_tc);
  w.put(n_rest);
  w.put(sum_r);
  w.put(sum_r_pair);
  w.put(sum_r_plate);
  for (const BatchMean* b : {&lambda_, &zbar_, &zcm_, &energy_, &diss_, &energy_paired_}) b->save(w);
  w.put(v_min);
  w.put(v_max);
  w.put_bool(have_prev_);
  w.put(prev_d_);
  w.put(prev_t_);
}

void Measurement::load_state(ckpt::Reader& r) {
  for (Histogram* h : {&r_all, &r_pair, &r_plate, &v_hist}) {
    get_hist(r, *h);
    if (h->counts.empty()) r.fail("an empty histogram");
  }
  if (r_all.bins() != p_.r_bins || r_pair.bins() != p_.r_bins || r_plate.bins() != p_.r_bins ||
      v_hist.bins() != p_.v_bins)
    r.fail("histogram bins differ from the parameters");
  r.get_vec(r_sequence);
  r_sequence_truncated = r.get_bool();
  const auto rows = r.get<std::uint64_t>();
  series.clear();
  for (std::uint64_t i = 0; i < rows; ++i) {
    SampleRow s{};
    s.t_cycles = r.get<double>();
    s.lambda_inst = r.get<double>();
    s.zbar_inst = r.get<double>();
    s.zcm_d = r.get<double>();
    s.energy = r.get<double>();
    s.n_resting = r.get<double>();
    series.push_back(s);
  }
  n_coll = r.get<std::uint64_t>();
  n_pair = r.get<std::uint64_t>();
  n_plate = r.get<std::uint64_t>();
  n_tc = r.get<std::uint64_t>();
  n_rest = r.get<std::uint64_t>();
  sum_r = r.get<double>();
  sum_r_pair = r.get<double>();
  sum_r_plate = r.get<double>();
  for (BatchMean* b : {&lambda_, &zbar_, &zcm_, &energy_, &diss_, &energy_paired_}) b->load(r);
  v_min = r.get<double>();
  v_max = r.get<double>();
  have_prev_ = r.get_bool();
  prev_d_ = r.get<double>();
  prev_t_ = r.get<double>();
}

// ---- Session ---------------------------------------------------------------------------------------

void Session::save_state(ckpt::Writer& w) const {
  w.put(warm_target_);
  w.put(warm_done_);
  w.put_bool(measuring_);
  w.put(t0_);
  w.put(k_);
  w.put(stats_t0_s_);
  w.put(stats_t0_cycles_);
  w.put(coll_base_);
  e_->save_state(w);
  w.put_params(m_->params());
  w.put_bool(m_->keeps_sequence());
  w.put_bool(m_->keeps_series());
  m_->save_state(w);
}

void Session::load_state(ckpt::Reader& r) {
  warm_target_ = r.get<std::uint64_t>();
  warm_done_ = r.get<std::uint64_t>();
  measuring_ = r.get_bool();
  t0_ = r.get<double>();
  k_ = r.get<std::uint64_t>();
  stats_t0_s_ = r.get<double>();
  stats_t0_cycles_ = r.get<double>();
  coll_base_ = r.get<std::uint64_t>();
  e_->load_state(r);
  Params mp = r.get_params();
  // The measurement was built from the engine's parameters (Session, reconfigure); whatever load_checkpoint's
  // `adjust` changed there (the planned cycles) is changed here too.
  mp.cycles = e_->params().cycles;
  const bool keep_seq = r.get_bool(), keep_series = r.get_bool();
  m_ = std::make_shared<Measurement>(mp, keep_seq, keep_series);
  m_->load_state(r);
  attach_observers();
  rate_coll_ = total_collisions();
  rate_wall_ = Clock::now();
  coll_per_s_ = 0;
}

// ---- files -----------------------------------------------------------------------------------------

std::string save_checkpoint(const Session& s) {
  ckpt::Writer w;
  w.put_string(MICROBED_VERSION);
  w.put_params(s.params());
  const SessionOptions& o = s.options();
  w.put_bool(o.keep_sequence);
  w.put_bool(o.keep_series);
  w.put_bool(o.warm_up);
  w.put(o.sample_limit);
  s.save_state(w);
  w.put(kEndMarker);
  const std::string& payload = w.bytes();
  std::string out;
  out.reserve(kHeaderBytes + payload.size() + kTrailerBytes);
  out.append(kCheckpointMagic, sizeof kCheckpointMagic);
  const std::uint32_t format = kCheckpointFormat;
  const std::uint64_t size = payload.size();
  out.append(reinterpret_cast<const char*>(&format), sizeof format);
  out.append(reinterpret_cast<const char*>(&size), sizeof size);
  out += payload;
  const std::uint32_t crc = crc32_of(out);
  out.append(reinterpret_cast<const char*>(&crc), sizeof crc);
  return out;
}

void write_checkpoint(const fs::path& file, const Session& s) {
  io::write_atomic(file, save_checkpoint(s));
}

std::unique_ptr<Session> load_checkpoint(std::string_view b, const std::string& name,
                                         const std::function<void(Params&)>& adjust) {
  const auto bad = [&](const std::string& what) {
    return CheckpointError(fmt::format("{}: {}", name, what));
  };
  if (b.size() < sizeof kCheckpointMagic ||
      std::memcmp(b.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0)
    throw bad("not a microbed checkpoint (no MBCKPT magic)");
  if (b.size() < kHeaderBytes)
    throw bad(fmt::format("truncated ({} bytes, shorter than the header)", b.size()));
  std::uint32_t format = 0;
  std::uint64_t size = 0;
  std::memcpy(&format, b.data() + 8, sizeof format);
  std::memcpy(&size, b.data() + 12, sizeof size);
  if (format != kCheckpointFormat)
    throw bad(fmt::format("checkpoint format version {}; this microbed reads version {}", format,
                          kCheckpointFormat));
  const std::size_t room =
      b.size() >= kHeaderBytes + kTrailerBytes ? b.size() - kHeaderBytes - kTrailerBytes : 0;
  if (b.size() < kHeaderBytes + kTrailerBytes || size > room)
    throw bad(fmt::format("truncated ({} bytes; the header announces {})", b.size(),
                          size + kHeaderBytes + kTrailerBytes));
  if (size != room)
    throw bad(fmt::format("{} bytes; the header announces {} (trailing data)", b.size(),
                          size + kHeaderBytes + kTrailerBytes));
  std::uint32_t crc = 0;
  std::memcpy(&crc, b.data() + kHeaderBytes + size, sizeof crc);
  if (crc32_of(b.substr(0, kHeaderBytes + size)) != crc)
    throw bad("checksum mismatch: the file is corrupted");
  try {
    ckpt::Reader r(b.substr(kHeaderBytes, size));
    const std::string version = r.get_string();
    if (version != MICROBED_VERSION)
      throw CheckpointError(fmt::format(
          "written by microbed {}, this is microbed {} (a run resumes in the version that began it)", version,
          MICROBED_VERSION));
    Params p = r.get_params();
    if (const auto errs = p.validate_all(); !errs.empty()) r.fail("parameters: " + errs.front());
    if (adjust) {
      adjust(p);
      if (const auto errs = p.validate_all(); !errs.empty()) throw CheckpointError(errs.front());
    }
    SessionOptions o;
    o.keep_sequence = r.get_bool();
    o.keep_series = r.get_bool();
    o.warm_up = r.get_bool();
    o.sample_limit = r.get<std::uint64_t>();
    auto s = std::make_unique<Session>(p, o);
    s->load_state(r);
    if (r.get<std::uint32_t>() != kEndMarker || !r.at_end()) r.fail("no end marker where the payload ends");
    return s;
  } catch (const CheckpointError& e) {
    throw bad(e.what());
  } catch (const std::invalid_argument& e) {  // the Engine refused the parameters
    throw bad(std::string("malformed checkpoint (") + e.what() + ")");
  }
}

std::unique_ptr<Session> read_checkpoint(const fs::path& file, const std::function<void(Params&)>& adjust) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw CheckpointError(fmt::format("{}: no such file", file.string()));
  if (!fs::is_regular_file(file, ec))
    throw CheckpointError(fmt::format("{}: not a regular file", file.string()));
  std::string bytes;
  try {
    bytes = io::read_file(file);
  } catch (const std::exception& e) {
    throw CheckpointError(e.what());
  }
  return load_checkpoint(bytes, file.string(), adjust);
}

}  // namespace microbed
