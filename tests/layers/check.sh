#!/bin/sh
# The layering rules the code keeps (ctest `layers`): libraries never include
# the application, evaluation never reaches into flight code, and torch stays
# inside perception and train. Prints each offending include; exits 1 if any.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
bad=0
report() {
  if [ -n "$2" ]; then
    echo "$1:"
    echo "$2"
    bad=1
  fi
}
report "src/ includes apps/" "$(grep -rn '#include "\(\.\./\)*apps/' src || true)"
report "src/eval includes src/vehicle" "$(grep -rn '#include "vehicle/' src/eval || true)"
report "torch outside perception and train" \
  "$(grep -rln '#include <torch/' src apps | grep -v '^src/perception/\|^src/train/' || true)"
exit $bad
