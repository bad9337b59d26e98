#pragma once
// Slurm job arrays for sharded commands (`microbed sweep`, and any command that shards the same way:
// --shard K/M, --out DIR, --jobs N, and a merge step). See docs/STUDY.md, "On a Slurm cluster".
//
// A command that supports Slurm does three things:
//   1. add_slurm_options(app, sa) next to its own options;
//   2. after parsing and expanding its grid, when sa.active(): fill a SlurmJob (the task's words from
//      given_words(app, drop), the merge steps, the point count, --out, --jobs);
//   3. return slurm_main(job, sa) instead of running.
// Files written (FILE = --slurm-script, or --out/slurm/<command>.sbatch with --slurm-submit):
//   FILE          the array script: task K of M runs `<command> ... --shard K/M --out OUT/shard-K`
//   FILE.merge    the merge step: the job's merge steps over the shard folders that exist
//   OUT/slurm/logs/   the jobs' stdout+stderr (%x-%A_%a.out, %x-%j.out)
#include <CLI/CLI.hpp>
#include <cstddef>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace microbed::study {

struct SlurmArgs {
  std::string script;  // --slurm-script FILE
  int tasks = 0;       // --slurm-tasks M (0 = min(points, 64))
  bool tasks_given = false;
  std::vector<std::string> opts;  // --slurm-opt K=V (each becomes #SBATCH --K=V)
  bool submit = false;            // --slurm-submit
  bool wait = false;              // --wait (with --slurm-submit)
  bool allow_partial = false;     // --allow-partial: the merge step writes what there is
  bool active() const { return !script.empty() || submit; }
};
// Adds --slurm-script, --slurm-tasks, --slurm-opt, --slurm-submit, --wait, --allow-partial.
void add_slurm_options(CLI::App& app, SlurmArgs& sa);
// Adds --jobs,-j N (points at once, 0 = all cores) and --shard K/M, as every sharded command takes them.
void add_shard_options(CLI::App& app, int& jobs, std::string& shard_text);
// Long names (without dashes) of the options add_slurm_options adds: a task never gets them.
const std::set<std::string>& slurm_option_names();
// Throws cli::UsageError when a Slurm-only option (--slurm-tasks, --slurm-opt, --wait, --allow-partial)
// is given without --slurm-script or --slurm-submit.
void check_slurm_args(const SlurmArgs& sa);

// The parsed command line as words, in the order of the app's options: `--name=value` per value given
// (`--name v1 v2` for an option that takes exactly several values at once), `--name` for a flag set
// (`--name=false` for one cleared), positionals as their values. Options whose long name (without
// dashes) is in `drop` are left out, and so is --help.
std::vector<std::string> given_words(const CLI::App& app, const std::set<std::string>& drop);

struct SlurmJob {
  std::string command;        // "sweep": jobs are named microbed-<command>, microbed-<command>-merge
  std::filesystem::path exe;  // the microbed binary (empty: this process's, /proc/self/exe)
  std::vector<std::string> task_words;  // words after the binary for one task, without the shard, out and
                                        // jobs options: e.g. {"sweep", "--gamma=1,2", "--seed=1:4:4"}
  std::string shard_option = "--shard", out_option = "--out", jobs_option = "--jobs";
  // The merge step: commands of words after the binary, run in order while they succeed. The word
  // "{shards}" expands to the shard folders that exist (one word each).
  std::vector<std::vector<std::string>> merge_steps;
  std::filesystem::path out;  // --out of the command (required)
  std::size_t points = 0;     // points in the whole grid
  int jobs = 0;               // --jobs of the command: threads per task = --cpus-per-task (0: 1)
  std::string table;          // the merge step's main output, named in messages (e.g. OUT/results.csv)
  std::string started_marker = "sweep.json";  // a file a task writes into its folder first: the merge step
                                              // merges the folders that have it, and names the tasks that
                                              // never started
};

// Everything a Slurm run needs, resolved and checked (UsageError on bad input), nothing written.
struct SlurmPlan {
  int tasks = 0;
  std::filesystem::path out, script, merge_script, logs;
  std::vector<std::pair<std::string, std::string>> sbatch;        // array script #SBATCH options
  std::vector<std::pair<std::string, std::string>> merge_sbatch;  // merge script #SBATCH options
  std::string array_text, merge_text;                             // the two scripts
};
SlurmPlan plan_slurm(const SlurmJob& job, const SlurmArgs& sa);
// The SlurmJob of a command sharded with --shard K/M --out DIR --jobs N: tasks run `command` with the
// app's options as given, those named in `drop`, the Slurm options, --out, --shard and --jobs left out.
// The caller adds the merge steps, the table and the started marker.
SlurmJob sharded_slurm_job(const std::string& command, const CLI::App& app, std::set<std::string> drop,
                           const std::string& out, int jobs, std::size_t points);
// The SlurmJob of `microbed sweep`: tasks run the command line of `app` (its --out, --shard, --jobs,
// --csv, --jsonl, --dry-run and Slurm options left out); the merge step is `microbed merge` of the shard
// folders into OUT/results.csv and OUT/results.jsonl (with --allow-partial when given). Another command
// (e.g. a map built on sweeps) fills its own SlurmJob the same way with its own merge steps.
SlurmJob sweep_slurm_job(const CLI::App& app, const SlurmArgs& sa, const std::string& out, int jobs,
                         std::size_t points);
// plan_slurm, write the scripts (atomically; the log folder created), print what was written; with
// --slurm-submit submit them (`sbatch` the array, then the merge with --dependency=afterany on it) and
// print "submitted array JOBID, merge JOBID"; with --wait wait for the merge job and return its exit
// status. Bad input: cli::UsageError (exit status 2 through cli::guarded_main).
int slurm_main(const SlurmJob& job, const SlurmArgs& sa);

}  // namespace microbed::study
