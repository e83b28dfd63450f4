# Sourced by every examples/NAME/run.sh, as
#   source "$(dirname "$0")/../example_setup.sh" NAME BUILD "$@"
# with BUILD "always" (install and build through .ci/setup: the README's first command) or
# "if-missing" (only when there is no binary yet). Either builds the relrad program alone, not the
# tests (`bash .ci/run` builds those). Sets root (the repository), here (the
# example's folder), relrad (the binary; RELRAD=path overrides it, and then nothing is built),
# out (out/NAME, created) and update_images (1 when run.sh was given --images: re-render the
# small PNGs committed in examples/NAME/images/).
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
here=$root/examples/$1
relrad=${RELRAD:-$root/build/relrad}
if [[ -z ${RELRAD:-} && ( $2 == always || ! -x $relrad ) ]]; then
  bash "$root/.ci/setup" --target relrad "$root/build"
fi
# step TEXT: one line per stage of an example, with the time since the example started.
example_start=$SECONDS
step() { echo "relrad example: $* ($((SECONDS - example_start)) s)"; }
out=$root/out/$1
mkdir -p "$out"
update_images=0
if [[ ${3:-} == --images ]]; then update_images=1; fi
