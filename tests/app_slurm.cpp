// Slurm scripts: the words of a parsed command line (what an array task runs) and the plan of the two
// scripts. The scripts run end to end in tests/e2e/slurm_script.sh and, on a real Slurm, slurm_array.sh.
#include <doctest/doctest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "microbed/app/cli.hpp"
#include "microbed/app/slurm.hpp"
#include "microbed/shell.hpp"

using namespace microbed;
using namespace microbed::study;

namespace {
// Parse `args` into an app with a sweep-like set of options; the words given_words returns.
std::vector<std::string> words_of(std::vector<std::string> args, const std::set<std::string>& drop = {}) {
  CLI::App app;
  std::string gamma, out, pos;
  int jobs = 0;
  bool quiet = false, validate = false;
  std::vector<std::string> vr;
  app.add_option("--gamma", gamma);
  app.add_option("--out", out);
  app.add_option("--jobs,-j", jobs);
  app.add_flag("--quiet,-q", quiet);
  app.add_flag("--validate", validate);
  app.add_option("--v-range", vr)->expected(2)->allow_extra_args(false);
  app.add_option("file", pos);
  SlurmArgs sa;
  add_slurm_options(app, sa);
  args.insert(args.begin(), "prog");
  std::vector<char*> av;
  for (auto& a : args) av.push_back(a.data());
  app.parse(static_cast<int>(av.size()), av.data());
  std::set<std::string> d = drop;
  d.insert(slurm_option_names().begin(), slurm_option_names().end());
  return given_words(app, d);
}
}  // namespace

TEST_CASE(
    "given_words: each form of an option given comes back as one canonical word, dropped and Slurm options "
    "do not") {
  using V = std::vector<std::string>;
  // Order is the app's option order, not the command line's; values starting with '-' stay one word.
  CHECK(words_of({"-q", "--gamma", "-1", "-j2", "--out=x"}) ==
        V{"--gamma=-1", "--out=x", "--jobs=2", "--quiet"});
  CHECK(words_of({"--validate=false", "--gamma", "1,log:2:8:3"}) ==
        V{"--gamma=1,log:2:8:3", "--validate=false"});
  CHECK(words_of({"--v-range", "-3", "3", "f.toml"}) == V{"--v-range", "-3", "3", "f.toml"});
  CHECK(words_of({"--gamma", "5", "--out", "o", "-j", "3"}, {"out", "jobs"}) == V{"--gamma=5"});
  // The Slurm options never reach a task.
  CHECK(words_of({"--gamma", "5", "--slurm-script", "s", "--slurm-tasks", "2", "--slurm-opt", "time=1:00",
                  "--slurm-submit", "--wait", "--allow-partial"}) == V{"--gamma=5"});
}

TEST_CASE("plan_slurm: tasks, CPUs and #SBATCH lines, bad input is a UsageError") {
  SlurmJob job;
  job.command = "sweep";
  job.exe = "/opt/microbed";
  job.task_words = {"sweep", "--gamma=3,10"};
  job.merge_steps = {{"merge", "{shards}", "--out", "/o/results.csv"}};
  job.out = "/o";
  job.points = 100;
  job.jobs = 4;
  SlurmArgs sa;
  sa.script = "/s/job.sbatch";
  SlurmPlan p = plan_slurm(job, sa);
  CHECK(p.tasks == 64);  // min(points, 64)
  CHECK(p.array_text.find("#SBATCH --array=1-64\n") != std::string::npos);
  CHECK(p.array_text.find("#SBATCH --cpus-per-task=4\n") != std::string::npos);
  CHECK(p.array_text.find("exec /opt/microbed sweep --gamma=3,10 --shard=\"$k/64\" --out=/o/shard-\"$k\" "
                          "--jobs=\"${SLURM_CPUS_PER_TASK:-4}\"\n") != std::string::npos);
  CHECK(p.merge_text.find("/opt/microbed merge \"${shards[@]}\" --out /o/results.csv") != std::string::npos);
  CHECK(p.merge_script == "/s/job.sbatch.merge");

  // --slurm-opt overrides a generated line and goes to both scripts (CPUs to the array only).
  sa.opts = {"cpus-per-task=8", "time=02:00:00", "comment=two words", "exclusive="};
  sa.tasks = 5;
  sa.tasks_given = true;
  p = plan_slurm(job, sa);
  CHECK(p.array_text.find("#SBATCH --array=1-5\n") != std::string::npos);
  CHECK(p.array_text.find("#SBATCH --cpus-per-task=8\n") != std::string::npos);
  CHECK(p.array_text.find("#SBATCH --cpus-per-task=4") == std::string::npos);
  CHECK(p.array_text.find("#SBATCH --comment=\"two words\"\n") != std::string::npos);
  CHECK(p.array_text.find("#SBATCH --exclusive\n") != std::string::npos);
  CHECK(p.merge_text.find("#SBATCH --time=02:00:00\n") != std::string::npos);
  CHECK(p.merge_text.find("cpus-per-task") == std::string::npos);

  // A path with a quote or a space is quoted for bash.
  job.out = "/my runs/it's";
  sa.opts.clear();
  p = plan_slurm(job, sa);
  CHECK(p.array_text.find("--out='/my runs/it'\\''s'/shard-\"$k\"") != std::string::npos);

  auto bad = [&](SlurmArgs a, std::size_t points = 100) {
    SlurmJob j = job;
    j.points = points;
    CHECK_THROWS_AS(plan_slurm(j, a), cli::UsageError);
  };
  SlurmArgs b = sa;
  b.tasks = 0;
  bad(b);
  b.tasks = 101;
  bad(b);
  b.tasks = 3;
  bad(b, 2);  // more tasks than points
  b = sa;
  b.opts = {"time"};
  bad(b);
  b.opts = {"array=1-4"};
  bad(b);
  b.opts = {"-t=1"};
  bad(b);
  b.opts = {"time=1\n#SBATCH --x"};
  bad(b);
  SlurmJob no_out = job;
  no_out.out.clear();
  CHECK_THROWS_AS(plan_slurm(no_out, sa), cli::UsageError);
}

TEST_CASE("check_slurm_args: Slurm-only options without a script or a submission are refused") {
  SlurmArgs a;
  CHECK_NOTHROW(check_slurm_args(a));
  a.wait = true;
  CHECK_THROWS_AS(check_slurm_args(a), cli::UsageError);
  a.script = "f";
  CHECK_THROWS_AS(check_slurm_args(a), cli::UsageError);  // --wait needs --slurm-submit
  a.submit = true;
  CHECK_NOTHROW(check_slurm_args(a));
  SlurmArgs t;
  t.tasks_given = true;
  CHECK_THROWS_AS(check_slurm_args(t), cli::UsageError);
  SlurmArgs o;
  o.opts = {"time=1"};
  CHECK_THROWS_AS(check_slurm_args(o), cli::UsageError);
  SlurmArgs p;
  p.allow_partial = true;
  CHECK_THROWS_AS(check_slurm_args(p), cli::UsageError);
}

TEST_CASE("shell::quote: plainly safe words as they are, anything else single-quoted for sh") {
  CHECK(shell::quote("out/run-1_a.b:c=d,e+f@g%h") == "out/run-1_a.b:c=d,e+f@g%h");
  CHECK(shell::quote("") == "''");
  CHECK(shell::quote("a b") == "'a b'");
  CHECK(shell::quote("$HOME") == "'$HOME'");
  CHECK(shell::quote("it's") == "'it'\\''s'");
  CHECK(shell::words({"run", "--out", "my dir"}) == "run --out 'my dir'");
}

TEST_CASE("shell::find_in_path: the first executable of that name on PATH, none when PATH lacks it") {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", "/nonexistent-dir:/bin:/usr/bin", 1);
  const std::string sh = shell::find_in_path("sh");
  CHECK((sh == "/bin/sh" || sh == "/usr/bin/sh"));
  CHECK(shell::find_in_path("no-such-program-microbed").empty());
  ::setenv("PATH", "/", 1);
  CHECK(shell::find_in_path("usr").empty());  // /usr is a folder (executable bit set), not a program
  ::unsetenv("PATH");
  CHECK(shell::find_in_path("sh").empty());
  if (old) ::setenv("PATH", saved.c_str(), 1);
}
