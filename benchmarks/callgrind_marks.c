/* The guard's count mode (benchmarks/ab.py --count): callgrind's client requests around one timed batch.
 *
 * The worker runs under `valgrind --tool=callgrind --instr-atstart=no --collect-atstart=no`: nothing is
 * instrumented (Python's start, numba's loading of its cache) until count_start, which zeroes the counts and
 * starts instrumenting and collecting; count_stop stops collecting, writes the counts to a dump of their own
 * (its description names the batch) and stops instrumenting. Built by ab.py with the C compiler and
 * valgrind's headers (Debian's valgrind package).
 */
#include <valgrind/callgrind.h>

void count_start(void) {
    CALLGRIND_ZERO_STATS;
    CALLGRIND_START_INSTRUMENTATION;
    CALLGRIND_TOGGLE_COLLECT;
}

void count_stop(const char *name) {
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT(name);
    CALLGRIND_STOP_INSTRUMENTATION;
}
