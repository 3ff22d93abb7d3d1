#!/usr/bin/env bash
# Builds the C library, compiles examples/translate.c and examples/stream.c against include/motionstyle.h with
# cc, writes a model with the CLI's `motionstyle demo` (synthetic walkers), and runs both examples under
# valgrind: any invalid access or leak fails (issue 17 item 4). Run from anywhere; needs cargo, cc and valgrind
# (installed with apt-get when missing and possible). Set MOTIONSTYLE_FFI_PROFILE=release to test the release
# build.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
profile="${MOTIONSTYLE_FFI_PROFILE:-debug}"
target="${CARGO_TARGET_DIR:-$root/target}"
case "$profile" in
  debug) cargo_profile=() ;;
  release) cargo_profile=(--release) ;;
  *) echo "MOTIONSTYLE_FFI_PROFILE must be debug or release, not $profile" >&2; exit 2 ;;
esac
lib="$target/$profile"

if ! command -v valgrind >/dev/null 2>&1; then
  if command -v apt-get >/dev/null 2>&1; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind >/dev/null
  else
    echo "valgrind is missing and apt-get is not available" >&2
    exit 1
  fi
fi

cd "$root"
cargo build -q "${cargo_profile[@]}" -p motionstyle-ffi -p motionstyle-cli

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

for example in translate stream; do
  cc -std=c11 -Wall -Wextra -Werror -pedantic -g -I "$here/include" "$here/examples/$example.c" \
    -L "$lib" -lmotionstyle_ffi -Wl,-rpath,"$lib" -o "$work/$example"
done

"$lib/motionstyle" demo --out "$work/demo" >/dev/null
model="$work/demo/model.json"
# A neutral take of the demo's walkers, and a style the model translates into.
input="$(ls "$work"/demo/neutral_*.bvh | head -n 1)"
style="$(ls "$work"/demo/*.bvh | sed 's|.*/||; s|_.*||' | grep -v '^neutral$' | sort -u | head -n 1)"

grind=(valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect,possible --quiet)
"${grind[@]}" "$work/translate" "$model" "$input" "$style" "$work/out.bvh"
"${grind[@]}" "$work/stream" "$model" "$input" "$style"
echo "ffi ci: the C examples passed under valgrind (model $model, $input -> $style; translate and stream)"
