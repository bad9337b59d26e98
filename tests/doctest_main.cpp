// The doctest main of every test executable, with one check doctest lacks: a run filtered to test cases
// (`--test-case=NAME`, as CTest runs each discovered case) that matches none fails instead of passing.
// Without it a case CTest cannot name — a ';' in a TEST_CASE name splits it into two list items — is
// "Passed" without running. A case that matches but is skipped by decorator (doctest::skip) exits 77, which
// CTest reports as skipped (SKIP_RETURN_CODE in tests/CMakeLists.txt).
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdio>
#include <cstring>
#include <string>

namespace {

unsigned g_passing_filters = 0;       // test cases that passed the filters (and were not skipped)
bool g_skipped_by_decorator = false;  // a test case named by the filter was skipped by doctest::skip
std::string g_filter;                 // the --test-case filter, unescaped ("\," is ",")

struct FilterCheck : doctest::IReporter {
  explicit FilterCheck(const doctest::ContextOptions&) {}
  void report_query(const doctest::QueryData&) override {}
  void test_run_start() override {}
  void test_run_end(const doctest::TestRunStats& s) override {
    g_passing_filters = s.numTestCasesPassingFilters;
  }
  void test_case_start(const doctest::TestCaseData&) override {}
  void test_case_reenter(const doctest::TestCaseData&) override {}
  void test_case_end(const doctest::CurrentTestCaseStats&) override {}
  void test_case_exception(const doctest::TestCaseException&) override {}
  void subcase_start(const doctest::SubcaseSignature&) override {}
  void subcase_end() override {}
  void log_assert(const doctest::AssertData&) override {}
  void log_message(const doctest::MessageData&) override {}
  void test_case_skipped(const doctest::TestCaseData& tc) override {
    if (tc.m_skip && !g_filter.empty() && g_filter == tc.m_name) g_skipped_by_decorator = true;
  }
};

std::string filter_of(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    for (const char* opt : {"--test-case=", "-tc=", "--dt-test-case="}) {
      const std::size_t n = std::strlen(opt);
      if (std::strncmp(argv[i], opt, n) != 0) continue;
      std::string f;
      for (const char* c = argv[i] + n; *c; ++c) {
        if (*c == '\\' && c[1] == ',') ++c;
        f += *c;
      }
      return f;
    }
  return {};
}

}  // namespace

DOCTEST_REGISTER_LISTENER("filter-check", 1, FilterCheck);

int main(int argc, char** argv) {
  g_filter = filter_of(argc, argv);
  doctest::Context context(argc, argv);
  const int rc = context.run();
  if (context.shouldExit() || rc != 0 || g_filter.empty() || g_passing_filters > 0) return rc;
  if (g_skipped_by_decorator) return 77;
  std::fprintf(
      stderr, "doctest: no test case matches --test-case=%s (a ';' in a TEST_CASE name splits it in CTest)\n",
      g_filter.c_str());
  return 1;
}
