// Under the sanitize preset: Mesa/llvmpipe keeps process-lifetime allocations (the LLVM JIT, the gallium
// screen, glapi tables) that LeakSanitizer would report at exit although nothing of ours leaks. These
// suppressions apply to microbed_render_tests only; they name Mesa's libraries, never ours.
// (No test case: a check that this string lacks "microbed" would only restate the line below.)
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libLLVM\nleak:libgallium\nleak:libOSMesa\nleak:libglapi\nleak:swrast_dri\nleak:libdrm\n"
         "leak:llvmpipe\nleak:lp_\nleak:libfreetype\n";
}
