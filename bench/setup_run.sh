# Sourced by the bench scripts once $root and $build are set: $cli (the creepdem binary, checked), $work (a
# scratch folder removed on exit), and the project root as the working folder (the pipelines name their datasets
# relative to it).
cli="$build/bin/creepdem"
[ -x "$cli" ] || { echo "no creepdem in '$build'; pass --build DIR" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$root"
