#include "microbed/compare.hpp"

#include <algorithm>
#include <stdexcept>

#include "microbed/law_table.hpp"

namespace microbed {

namespace {

std::string allowed_laws() {
  return law_names() + ", " + kRandomAuto;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

}  // namespace

std::vector<CompareEntry> parse_compare(const std::string& list, bool has_r_pdf, bool allow_auto,
                                        bool has_r_table) {
  const std::string what = "--compare '" + list + "': ";
  std::vector<std::string> parts;
  std::size_t from = 0;
  for (;;) {
    const auto comma = list.find(',', from);
    parts.push_back(trim(list.substr(from, comma == std::string::npos ? std::string::npos : comma - from)));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  std::vector<CompareEntry> out;
  for (const std::string& t : parts) {
    if (t.empty())
      throw std::invalid_argument(what + "an empty entry; give 2 to 4 distinct laws of " + allowed_laws());
    CompareEntry e;
    if (t == kRandomAuto) {
      if (!allow_auto)
        throw std::invalid_argument(what + kRandomAuto + " is live only (microbed explore); here give " +
                                    std::string(law_name(Law::Random)) + " with --r-pdf FILE");
      e.law = Law::Random;
      e.random_auto = true;
    } else if (const auto l = parse_law(t)) {
      e.law = *l;
    } else {
      throw std::invalid_argument(what + "unknown law '" + t + "'; allowed: " + allowed_laws() +
                                  law_suggestion(t));
    }
    for (const CompareEntry& o : out)
      if (o.law == e.law)
        throw std::invalid_argument(what + "law '" + std::string(law_name(e.law)) +
                                    "' twice; each of the 2 to 4 laws once");
    out.push_back(e);
  }
  if (static_cast<int>(out.size()) < kCompareMin || static_cast<int>(out.size()) > kCompareMax)
    throw std::invalid_argument(what + std::to_string(out.size()) + (out.size() == 1 ? " law" : " laws") +
                                "; give 2 to 4 distinct laws of " + allowed_laws());
  const bool has_eq1 =
      std::any_of(out.begin(), out.end(), [](const CompareEntry& e) { return e.law == Law::Vdrc; });
  const std::string eq1(law_name(Law::Vdrc));
  for (const CompareEntry& e : out) {
    if (e.random_auto && !has_eq1)
      throw std::invalid_argument(what + kRandomAuto + " draws r from the VDRC column's PDF: put " + eq1 +
                                  " in the list too");
    if (e.law == Law::Random && !e.random_auto && !has_r_pdf)
      throw std::invalid_argument(what + std::string(law_name(Law::Random)) +
                                  " needs a PDF of r: give --r-pdf FILE, or use " + kRandomAuto + " (with " +
                                  eq1 + ")");
    if (e.law == Law::Table && !has_r_table)
      throw std::invalid_argument(what + std::string(law_name(Law::Table)) +
                                  " needs a measured r(v): give --r-table FILE");
  }
  return out;
}

std::string compare_example() {
  return std::string(law_name(Law::Crc)) + "," + std::string(law_name(Law::Vdrc));
}

std::string compare_names(const std::vector<CompareEntry>& laws) {
  std::string s;
  for (const CompareEntry& e : laws) {
    if (!s.empty()) s += ',';
    s += e.name();
  }
  return s;
}

std::vector<Params> compare_params(const Params& base, const std::vector<CompareEntry>& laws) {
  std::vector<Params> out;
  for (const CompareEntry& e : laws) {
    Params p = base;
    p.law = e.law;
    if (e.random_auto) {
      p.r_pdf.clear();
      p.r_pdf_edges.clear();
      p.r_pdf_density.clear();
    }
    out.push_back(std::move(p));
  }
  return out;
}

bool set_random_pdf(const Histogram& h, Params& p) {
  if (h.total == 0 || h.bins() == 0) return false;
  double sum = 0;
  for (double c : h.counts) sum += c;
  if (sum <= 0) return false;
  p.law = Law::Random;
  p.r_pdf.clear();
  p.r_pdf_edges.resize(static_cast<std::size_t>(h.bins() + 1));
  p.r_pdf_density.resize(static_cast<std::size_t>(h.bins()));
  for (int b = 0; b <= h.bins(); ++b) p.r_pdf_edges[static_cast<std::size_t>(b)] = h.lo + b * h.width();
  for (int b = 0; b < h.bins(); ++b)
    p.r_pdf_density[static_cast<std::size_t>(b)] = h.counts[static_cast<std::size_t>(b)] / (sum * h.width());
  return true;
}

LockStep::LockStep(int k) : k_(std::max(1, k)), errors_(static_cast<std::size_t>(std::max(1, k))) {
  for (int i = 1; i < k_; ++i) threads_.emplace_back([this, i] { worker(i); });
}

LockStep::~LockStep() {
  {
    std::lock_guard lk(mu_);
    quit_ = true;
  }
  go_.notify_all();
  for (auto& t : threads_) t.join();
}

void LockStep::worker(int i) {
  std::uint64_t seen = 0;
  for (;;) {
    const std::function<void(int)>* job = nullptr;
    {
      std::unique_lock lk(mu_);
      go_.wait(lk, [&] { return quit_ || generation_ != seen; });
      if (quit_) return;
      seen = generation_;
      job = job_;
    }
    try {
      (*job)(i);
    } catch (...) {
      errors_[static_cast<std::size_t>(i)] = std::current_exception();
    }
    {
      std::lock_guard lk(mu_);
      if (--pending_ == 0) done_.notify_one();
    }
  }
}

void LockStep::run(const std::function<void(int)>& job) {
  std::fill(errors_.begin(), errors_.end(), nullptr);
  if (k_ > 1) {
    {
      std::lock_guard lk(mu_);
      job_ = &job;
      pending_ = k_ - 1;
      ++generation_;
    }
    go_.notify_all();
  }
  try {
    job(0);
  } catch (...) {
    errors_[0] = std::current_exception();
  }
  if (k_ > 1) {
    std::unique_lock lk(mu_);
    done_.wait(lk, [&] { return pending_ == 0; });
    job_ = nullptr;
  }
  for (const auto& e : errors_)
    if (e) std::rethrow_exception(e);
}

void LockStep::advance_to(const std::vector<Session*>& cols, double t_cycles) {
  if (static_cast<int>(cols.size()) > k_) throw std::invalid_argument("LockStep: more columns than threads");
  run([&](int i) {
    if (i < static_cast<int>(cols.size()) && cols[static_cast<std::size_t>(i)])
      cols[static_cast<std::size_t>(i)]->advance_to(t_cycles);
  });
}

}  // namespace microbed
