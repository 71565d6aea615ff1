#!/usr/bin/env bash
# The skip gate (scripts/check-skips.sh) fails on a skip that tests/allowed_skips.txt
# does not list, in ctest's log and in a GoogleTest binary's, and passes listed ones.
set -uo pipefail
gate=$1
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
printf '%s\n' '  7/298 Test #258: Nifti.ReadsTheRealHeadScanBitExactly ....***Skipped   0.02 sec' \
  'The following tests did not run:' '	258 - Nifti.ReadsTheRealHeadScanBitExactly (Skipped)' > "$d/ctest.log"
printf '%s\n' '[  SKIPPED ] Dicom.ReadsARealScannerFile (0 ms)' > "$d/gtest.log"
printf '%s\n' '[  SKIPPED ] CpuPlan.TheBareLoopRunsPinnedAndReportsItsUsage (1 ms)' \
  '	12 - CpuPlan.ThreadsStartedWhileConfinedStayOffTheHapticCpu (Skipped)' > "$d/listed.log"
printf '%s\n' '100% tests passed, 0 tests failed out of 298' > "$d/clean.log"
fail=0
"$gate" "$d/ctest.log" 2>/dev/null && { echo "an unlisted ctest skip passed the gate"; fail=1; }
"$gate" "$d/gtest.log" 2>/dev/null && { echo "an unlisted GoogleTest skip passed the gate"; fail=1; }
"$gate" "$d/listed.log" > /dev/null || { echo "listed skips failed the gate"; fail=1; }
"$gate" "$d/clean.log" > /dev/null || { echo "a log with no skips failed the gate"; fail=1; }
exit $fail
