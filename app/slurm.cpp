// Slurm job arrays for sharded commands: the sbatch scripts, submission, waiting. See slurm.hpp.
#include "microbed/app/slurm.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "microbed/app/cli.hpp"
#include "microbed/io.hpp"
#include "microbed/shell.hpp"

namespace microbed::study {

namespace fs = std::filesystem;

namespace {

constexpr int kDefaultMaxTasks = 64;

std::string sbatch_line(const std::pair<std::string, std::string>& kv) {
  const auto& [k, v] = kv;
  if (v.empty()) return "#SBATCH --" + k + "\n";
  const bool space = v.find_first_of(" \t") != std::string::npos;
  return "#SBATCH --" + k + "=" + (space ? "\"" + v + "\"" : v) + "\n";
}

// Set key k to v in an ordered option list (replacing an earlier value).
void set_opt(std::vector<std::pair<std::string, std::string>>& opts, const std::string& k,
             const std::string& v) {
  for (auto& kv : opts)
    if (kv.first == k) {
      kv.second = v;
      return;
    }
  opts.emplace_back(k, v);
}

struct Captured {
  int status = -1;  // exit status, 128 + signal when killed, -1 when it could not run
  std::string out;  // stdout and stderr together
};

// Run argv[0] (found on PATH) with its stdout and stderr captured; stdin from /dev/null.
Captured run_capture(const std::vector<std::string>& argv) {
  Captured c;
  int fds[2];
  if (::pipe(fds) != 0) return c;
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return c;
  }
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    std::FILE* devnull = std::freopen("/dev/null", "r", stdin);
    (void)devnull;
    std::vector<char*> av;
    for (const auto& a : argv) av.push_back(const_cast<char*>(a.c_str()));
    av.push_back(nullptr);
    ::execvp(av[0], av.data());
    std::fprintf(stderr, "%s: %s\n", argv[0].c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(fds[1]);
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0)
      c.out.append(buf, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR)
      break;
  }
  ::close(fds[0]);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  c.status = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1;
  return c;
}

std::string first_line(const std::string& s) {
  std::string t = s.substr(0, s.find('\n'));
  return t.empty() ? "(no output)" : t;
}

// "JobId=5 JobName=x ... JobState=FAILED Reason=... ExitCode=1:0 ..." -> the value of key.
std::string field(const std::string& line, const std::string& key) {
  const std::string k = key + "=";
  std::size_t pos = 0;
  while ((pos = line.find(k, pos)) != std::string::npos) {
    if (pos == 0 || line[pos - 1] == ' ' || line[pos - 1] == '\n') {
      const std::size_t b = pos + k.size();
      return line.substr(b, line.find_first_of(" \n", b) - b);
    }
    pos += k.size();
  }
  return {};
}

bool terminal_state(const std::string& s) {
  static const char* kDone[] = {"COMPLETED", "FAILED",    "CANCELLED",     "TIMEOUT",  "NODE_FAIL",
                                "PREEMPTED", "BOOT_FAIL", "OUT_OF_MEMORY", "DEADLINE", "REVOKED"};
  return std::any_of(std::begin(kDone), std::end(kDone), [&](const char* d) { return s == d; });
}

// sbatch --parsable prints "JOBID" or "JOBID;CLUSTER".
std::string parse_job_id(const std::string& out) {
  std::string id = first_line(out);
  id = id.substr(0, id.find(';'));
  if (id.empty() || !std::all_of(id.begin(), id.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return {};
  return id;
}

// Wait for job `id` to end; its exit status (128 + signal when killed, 1 when it ended otherwise
// without a status). Prints its state changes on stderr.
int wait_for_job(const std::string& cmd, const std::string& id, const std::string& table) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  std::string last_state;
  int failures = 0;
  for (;;) {
    const Captured c = run_capture({"scontrol", "show", "job", "-o", id});
    const std::string state = c.status == 0 ? field(c.out, "JobState") : std::string();
    if (state.empty()) {
      if (++failures >= 5)
        throw std::runtime_error(
            fmt::format("lost track of merge job {}: scontrol: {}", id, first_line(c.out)));
    } else {
      failures = 0;
      if (state != last_state && !terminal_state(state)) {
        const std::string reason = field(c.out, "Reason");
        std::fprintf(stderr, "microbed %s: merge job %s %s%s\n", cmd.c_str(), id.c_str(), state.c_str(),
                     reason.empty() || reason == "None" ? "" : (" (" + reason + ")").c_str());
        last_state = state;
      }
      if (terminal_state(state)) {
        const std::string ec = field(c.out, "ExitCode");  // "status:signal"
        const int code = std::atoi(ec.c_str());
        const auto colon = ec.find(':');
        const int sig = colon == std::string::npos ? 0 : std::atoi(ec.c_str() + colon + 1);
        const int rc = code != 0 ? code : sig != 0 ? 128 + sig : state == "COMPLETED" ? 0 : 1;
        if (rc == 0) {
          std::fprintf(stderr, "microbed %s: merge job %s COMPLETED, exit 0; table in %s\n", cmd.c_str(),
                       id.c_str(), table.c_str());
        } else {
          const std::string log = field(c.out, "StdOut");
          std::fprintf(stderr, "microbed %s: merge job %s %s, exit %d; its log %s:\n", cmd.c_str(),
                       id.c_str(), state.c_str(), rc, log.c_str());
          std::string text;
          try {
            text = io::read_file(log);
          } catch (const std::exception&) {
            text = "(log not readable)\n";
          }
          std::fputs(text.c_str(), stderr);
        }
        return rc;
      }
    }
    // Poll every second at first, then more rarely (every 2 s after a minute, at most every 15 s): kind
    // to a busy controller, and a job's end is seen within a few percent of its run time.
    const double el = std::chrono::duration<double>(clock::now() - t0).count();
    std::this_thread::sleep_for(
        std::chrono::milliseconds(static_cast<int>(1000 * std::min(15.0, 1.0 + el / 60))));
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
void add_shard_options(CLI::App& app, int& jobs, std::string& shard_text) {
  app.add_option("--jobs,-j", jobs, "points run at once (default 0 = all cores)")
      ->type_name("INT")
      ->check(cli::non_empty("an integer >= 0 (0 = all cores)"));
  app.add_option("--shard", shard_text, "run only the K-th of M disjoint parts of the grid (default 1/1)")
      ->type_name("K/M");
}

void add_slurm_options(CLI::App& app, SlurmArgs& sa) {
  app.add_option("--slurm-script", sa.script,
                 "write a Slurm array script (one task per shard) to FILE and its merge step to FILE.merge")
      ->type_name("FILE")
      ->check(cli::non_empty("a file name"));
  cli::add_noted_option(app, "--slurm-tasks", sa.tasks, sa.tasks_given,
                        "array tasks = shards (default min(points, 64))")
      ->type_name("M");
  app.add_option("--slurm-opt", sa.opts,
                 "an sbatch option for the scripts, K=V (repeatable), e.g. time=02:00:00")
      ->type_name("K=V")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_flag(
      "--slurm-submit", sa.submit,
      "write the scripts under --out/slurm/ and submit them with sbatch (the merge after the array)");
  app.add_flag("--wait", sa.wait, "with --slurm-submit: wait for the merge job and exit with its status");
  app.add_flag("--allow-partial", sa.allow_partial,
               "Slurm merge step: write the table even when points are missing");
}

const std::set<std::string>& slurm_option_names() {
  static const std::set<std::string> s = {"slurm-script", "slurm-tasks", "slurm-opt",
                                          "slurm-submit", "wait",        "allow-partial"};
  return s;
}

void check_slurm_args(const SlurmArgs& sa) {
  if (sa.active()) {
    if (sa.wait && !sa.submit) throw cli::UsageError("--wait needs --slurm-submit");
    return;
  }
  if (sa.tasks_given) throw cli::UsageError("--slurm-tasks needs --slurm-script FILE or --slurm-submit");
  if (!sa.opts.empty()) throw cli::UsageError("--slurm-opt needs --slurm-script FILE or --slurm-submit");
  if (sa.wait) throw cli::UsageError("--wait needs --slurm-submit");
  if (sa.allow_partial) throw cli::UsageError("--allow-partial needs --slurm-script FILE or --slurm-submit");
}

std::vector<std::string> given_words(const CLI::App& app, const std::set<std::string>& drop) {
  std::vector<std::string> w;
  for (const CLI::Option* o : app.get_options()) {
    if (o->count() == 0 || o == app.get_help_ptr() || o == app.get_help_all_ptr()) continue;
    const auto& ln = o->get_lnames();
    const std::string name = !ln.empty()                ? ln[0]
                             : !o->get_snames().empty() ? o->get_snames()[0]
                                                        : o->get_name();
    if (drop.count(name)) continue;
    const std::string flag = !ln.empty() ? "--" + name : "-" + name;
    const auto& res = o->results();
    if (o->get_positional() && ln.empty() && o->get_snames().empty()) {
      w.insert(w.end(), res.begin(), res.end());
    } else if (o->get_expected_max() == 0) {  // a flag
      const std::string& v = res.empty() ? std::string("true") : res.back();
      w.push_back(v == "false" || v == "0" || v == "off" ? flag + "=false" : flag);
    } else if (const int n = o->get_items_expected_max(); n > 1 && n == o->get_items_expected_min()) {
      // Exactly n values an occurrence (e.g. --range LO HI): --name v1 .. vn per occurrence.
      for (std::size_t i = 0; i < res.size(); ++i) {
        if (i % static_cast<std::size_t>(n) == 0) w.push_back(flag);
        w.push_back(res[i]);
      }
    } else {
      for (const auto& r : res) w.push_back(flag + "=" + r);
    }
  }
  return w;
}

namespace {

// --slurm-opt K=V, each checked: an sbatch option name, one-line value, not the array.
std::vector<std::pair<std::string, std::string>> user_sbatch_options(const SlurmArgs& sa) {
  std::vector<std::pair<std::string, std::string>> user;
  for (const auto& o : sa.opts) {
    const auto eq = o.find('=');
    if (eq == std::string::npos)
      throw cli::UsageError(
          fmt::format("--slurm-opt '{}': must be K=V (an sbatch option without its dashes, "
                      "e.g. time=02:00:00 or partition=short; K= for one without a value)",
                      o));
    std::string k = o.substr(0, eq);
    const std::string v = o.substr(eq + 1);
    const bool name_ok = !k.empty() && std::isalpha(static_cast<unsigned char>(k[0])) &&
                         std::all_of(k.begin(), k.end(), [](char c) {
                           return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
                         });
    if (!name_ok)
      throw cli::UsageError(
          fmt::format("--slurm-opt '{}': '{}' is not an sbatch option name (letters, digits, '-')", o, k));
    if (v.find_first_of("\n\r") != std::string::npos)
      throw cli::UsageError(fmt::format("--slurm-opt '{}': the value must be one line", o));
    if (k == "array")
      throw cli::UsageError(fmt::format("--slurm-opt '{}': the array is set by --slurm-tasks M", o));
    user.emplace_back(k, v);
  }
  return user;
}

// The array script: task K runs shard K/M of the grid into OUT/shard-K.
std::string array_script(const SlurmJob& job, const SlurmPlan& p, const fs::path& exe, int cpus) {
  const std::string qout = shell::quote(p.out.string()), qexe = shell::quote(exe.string());
  std::string a;
  a += "#!/bin/bash\n";
  a += fmt::format("# Slurm job array of `microbed {}`, written by microbed {}.\n", job.command,
                   MICROBED_VERSION);
  a += fmt::format(
      "# Task K of {0} runs shard K/{0} of the grid ({1} points) into {2}/shard-K, keeping every\n", p.tasks,
      job.points, p.out.string());
  a +=
      "# finished point there. A task that was cancelled or failed: `sbatch --array=K THIS_FILE` reruns it\n";
  a += "# alone (it resumes), then `sbatch THIS_FILE.merge` writes the table. Both at once:\n";
  a += "#   sbatch --dependency=afterany:$(sbatch --parsable THIS_FILE) THIS_FILE.merge\n";
  for (const auto& kv : p.sbatch) a += sbatch_line(kv);
  a += "set -euo pipefail\n";
  a += "k=${SLURM_ARRAY_TASK_ID:?submit this with sbatch: it is a Slurm array script}\n";
  a += fmt::format(
      "if [ \"$k\" -lt 1 ] || [ \"$k\" -gt {0} ]; then echo \"array task $k: not in 1..{0}\" >&2; exit 2; "
      "fi\n",
      p.tasks);
  std::vector<std::string> words = job.task_words;
  a += "exec " + qexe + " " + shell::words(words) + " " + job.shard_option + "=\"$k/" +
       std::to_string(p.tasks) + "\" " + job.out_option + "=" + qout + "/shard-\"$k\" " + job.jobs_option +
       "=\"${SLURM_CPUS_PER_TASK:-" + std::to_string(cpus) + "}\"\n";
  return a;
}

// The merge step: the table of the shard folders that started, failing (naming them) when points are missing.
std::string merge_script(const SlurmJob& job, const SlurmPlan& p, const fs::path& exe) {
  const std::string qout = shell::quote(p.out.string()), qexe = shell::quote(exe.string());
  const std::string qscript = shell::quote(p.script.string()), qmerge = shell::quote(p.merge_script.string());
  std::string m;
  m += "#!/bin/bash\n";
  m += fmt::format("# The merge step of {}: the table of the shard folders {}/shard-1..{}.\n",
                   p.script.string(), p.out.string(), p.tasks);
  m += "# Missing points make it fail, naming them; resubmit their array tasks (sbatch --array=K FILE), then "
       "this.\n";
  for (const auto& kv : p.merge_sbatch) m += sbatch_line(kv);
  m += "set -uo pipefail\n";
  m += fmt::format("out={} tasks={}\n", qout, p.tasks);
  m += "shards=() absent=()\n";
  m += "for k in $(seq 1 \"$tasks\"); do\n";
  m += "  if [ -f \"$out/shard-$k/" + job.started_marker +
       "\" ]; then shards+=(\"$out/shard-$k\"); else absent+=(\"$k\"); fi\n";
  m += "done\n";
  m += "[ ${#absent[@]} -eq 0 ] || echo \"merge step: array tasks that never started (no shard folder): "
       "${absent[*]}\" >&2\n";
  m += "if [ ${#shards[@]} -eq 0 ]; then\n";
  m += fmt::format("  echo \"merge step: nothing to merge in $out; submit the array first: sbatch \"{} >&2\n",
                   qscript);
  m += "  exit 1\n";
  m += "fi\n";
  m += "rc=0\n";
  for (const auto& step : job.merge_steps) {
    std::string line;
    for (const auto& w : step)
      line += " " + (w == "{shards}" ? std::string("\"${shards[@]}\"") : shell::quote(w));
    m += "[ $rc -ne 0 ] || { " + qexe + line + "; rc=$?; }\n";
  }
  m += "if [ $rc -ne 0 ]; then\n";
  m += fmt::format(
      "  echo \"merge step: exit $rc; resubmit the array tasks of the missing points' shards "
      "(sbatch --array=K[,K...] \"{}\"), then: sbatch \"{} >&2\n",
      qscript, qmerge);
  m += "fi\n";
  m += "exit $rc\n";
  return m;
}

}  // namespace

SlurmPlan plan_slurm(const SlurmJob& job, const SlurmArgs& sa) {
  SlurmPlan p;
  const std::string what = sa.submit ? "--slurm-submit" : "--slurm-script";
  if (job.out.empty())
    throw cli::UsageError(what + " needs --out DIR (the shard folders and the table go there)");
  if (job.points == 0) throw cli::UsageError(what + ": the grid has no points");
  const int max_tasks = static_cast<int>(std::min<std::size_t>(job.points, 1'000'000));
  if (sa.tasks_given && (sa.tasks < 1 || sa.tasks > max_tasks))
    throw cli::UsageError(
        fmt::format("--slurm-tasks {}: must be 1..{} (one task per shard; the grid has {} point{})", sa.tasks,
                    max_tasks, job.points, job.points == 1 ? "" : "s"));
  p.tasks = sa.tasks_given ? sa.tasks : std::min(max_tasks, kDefaultMaxTasks);
  if (job.jobs < 0) throw cli::UsageError(fmt::format("--jobs {}: must be >= 0", job.jobs));
  const int cpus = job.jobs > 0 ? job.jobs : 1;

  const auto user = user_sbatch_options(sa);

  std::error_code ec;
  p.out = fs::absolute(job.out, ec).lexically_normal();
  if (p.out.has_filename() == false) p.out = p.out.parent_path();
  const fs::path slurm_dir = p.out / "slurm";
  p.logs = slurm_dir / "logs";
  p.script = sa.script.empty() ? slurm_dir / (job.command + ".sbatch")
                               : fs::absolute(sa.script, ec).lexically_normal();
  p.merge_script = p.script;
  p.merge_script += ".merge";
  const fs::path cwd = fs::current_path(ec);
  const fs::path exe = !job.exe.empty() ? job.exe : fs::read_symlink("/proc/self/exe", ec);
  if (exe.empty()) throw std::runtime_error("cannot find this program's path (/proc/self/exe)");

  const std::string name = "microbed-" + job.command;
  set_opt(p.sbatch, "job-name", name);
  set_opt(p.sbatch, "array", fmt::format("1-{}", p.tasks));
  set_opt(p.sbatch, "cpus-per-task", std::to_string(cpus));
  set_opt(p.sbatch, "output", (p.logs / "%x-%A_%a.out").string());
  set_opt(p.sbatch, "chdir", cwd.string());
  set_opt(p.merge_sbatch, "job-name", name + "-merge");
  set_opt(p.merge_sbatch, "output", (p.logs / "%x-%j.out").string());
  set_opt(p.merge_sbatch, "chdir", cwd.string());
  for (const auto& [k, v] : user) {
    set_opt(p.sbatch, k, v);
    if (k != "cpus-per-task") set_opt(p.merge_sbatch, k, v);
  }

  p.array_text = array_script(job, p, exe, cpus);
  p.merge_text = merge_script(job, p, exe);
  return p;
}

SlurmJob sharded_slurm_job(const std::string& command, const CLI::App& app, std::set<std::string> drop,
                           const std::string& out, int jobs, std::size_t points) {
  for (const auto& n : slurm_option_names()) drop.insert(n);
  drop.insert({"out", "shard", "jobs"});
  SlurmJob job;
  job.command = command;
  job.task_words = {command};
  for (auto& w : given_words(app, drop)) job.task_words.push_back(std::move(w));
  job.out = out;
  job.points = points;
  job.jobs = jobs;
  return job;
}

SlurmJob sweep_slurm_job(const CLI::App& app, const SlurmArgs& sa, const std::string& out, int jobs,
                         std::size_t points) {
  SlurmJob job = sharded_slurm_job("sweep", app, {"csv", "jsonl", "dry-run"}, out, jobs, points);
  std::error_code ec;
  const fs::path o = fs::absolute(out, ec).lexically_normal();
  for (const char* table : {"results.csv", "results.jsonl"}) {
    std::vector<std::string> step = {"merge", "{shards}", "--out", (o / table).string()};
    if (sa.allow_partial) step.push_back("--allow-partial");
    job.merge_steps.push_back(step);
  }
  job.table = (o / "results.csv").string();
  return job;
}

int slurm_main(const SlurmJob& job, const SlurmArgs& sa) {
  check_slurm_args(sa);
  const std::string cmd = job.command;
  // Everything is checked before anything is written or submitted.
  if (sa.submit && shell::find_in_path("sbatch").empty())
    throw cli::UsageError(
        "--slurm-submit: sbatch not found on PATH (use --slurm-script FILE and submit it where "
        "Slurm is)");
  if (sa.wait && shell::find_in_path("scontrol").empty())
    throw cli::UsageError(
        "--wait: scontrol not found on PATH (it comes with sbatch, in Slurm's client tools)");
  SlurmPlan p = plan_slurm(job, sa);
  const std::string opt = sa.script.empty() ? "--out" : "--slurm-script";
  const fs::path sdir = p.script.parent_path();
  const auto inside_out = [&] {
    const auto rel = sdir.lexically_relative(p.out);
    return !rel.empty() && *rel.begin() != "..";
  }();
  if (!inside_out) cli::usable_out_file("--slurm-script", p.script.string());
  std::error_code ec;
  if (fs::is_directory(p.merge_script, ec))
    throw cli::UsageError(
        fmt::format("--slurm-script '{}': {} is a folder", sa.script, p.merge_script.string()));
  cli::usable_out_dir("--out", p.out.string());
  cli::usable_out_dir("--out", p.logs.string());
  if (inside_out) {
    cli::usable_out_dir(opt, sdir.string());
    cli::usable_out_file(opt, p.script.string());
  }
  io::write_atomic(p.script, p.array_text);
  io::write_atomic(p.merge_script, p.merge_text);
  for (const auto& f : {p.script, p.merge_script})
    fs::permissions(f, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add, ec);
  const int cpus = job.jobs > 0 ? job.jobs : 1;
  std::fprintf(stderr, "microbed %s: wrote %s (array of %d task%s, %d CPU%s each, %zu points) and %s\n",
               cmd.c_str(), p.script.c_str(), p.tasks, p.tasks == 1 ? "" : "s", cpus, cpus == 1 ? "" : "s",
               job.points, p.merge_script.c_str());
  if (!sa.submit) {
    std::fprintf(
        stderr, "microbed %s: submit with: sbatch --dependency=afterany:$(sbatch --parsable %s) %s\n",
        cmd.c_str(), shell::quote(p.script.string()).c_str(), shell::quote(p.merge_script.string()).c_str());
    return 0;
  }
  const Captured a = run_capture({"sbatch", "--parsable", p.script.string()});
  const std::string aid = a.status == 0 ? parse_job_id(a.out) : std::string();
  if (aid.empty()) {
    std::fprintf(stderr, "microbed %s: sbatch %s failed (exit %d): %s\n", cmd.c_str(), p.script.c_str(),
                 a.status, first_line(a.out).c_str());
    return 1;
  }
  const Captured mg =
      run_capture({"sbatch", "--parsable", "--dependency=afterany:" + aid, p.merge_script.string()});
  const std::string mid = mg.status == 0 ? parse_job_id(mg.out) : std::string();
  if (mid.empty()) {
    std::fprintf(stderr,
                 "microbed %s: array job %s submitted, but sbatch of the merge step failed (exit %d): %s\n",
                 cmd.c_str(), aid.c_str(), mg.status, first_line(mg.out).c_str());
    return 1;
  }
  std::printf("submitted array %s, merge %s\n", aid.c_str(), mid.c_str());
  std::fflush(stdout);
  if (!sa.wait) return 0;
  return wait_for_job(cmd, mid, job.table);
}

}  // namespace microbed::study
