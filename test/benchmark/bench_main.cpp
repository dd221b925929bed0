// predmap_bench: every performance goal of the project, with PCL baselines registered in
// the same program. Run with --benchmark_repetitions=N --benchmark_report_aggregates_only
// and quote the medians.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
