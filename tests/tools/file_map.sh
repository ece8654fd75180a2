#!/usr/bin/env bash
# The file map of docs/architecture.md, from the first sentence of each file's header comment.
#
#   tests/tools/file_map.sh          print the map (Markdown)
#   tests/tools/file_map.sh --write  replace the map between docs/architecture.md's markers
#   tests/tools/file_map.sh --check  exit 1 when the map there is stale (a ctest runs this)
#
# A header (.hpp, or the .comp/.glsl of compute/shaders, or a script of deploy/) says what its
# file is for in its first comment lines; a .cpp with a .hpp beside it is the same unit and is not
# listed again.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
doc=$root/docs/architecture.md
begin='<!-- file-map:begin (tests/tools/file_map.sh --write) -->'
end='<!-- file-map:end -->'

# The first sentence of the leading comment block of $1 (// or # lines; shebang skipped).
summary() {
  awk '
    NR == 1 && /^#!/ { next }
    /^[[:space:]]*(\/\/|#)/ {
      line = $0; sub(/^[[:space:]]*(\/\/|#)[[:space:]]?/, "", line)
      if (line ~ /^(pragma|version|extension|include|define)/) { if (text != "") exit; next }
      text = text (text == "" ? "" : " ") line
      if (match(text, /[.!?]( [A-Z`]|$)/)) { print substr(text, 1, RSTART); found = 1; exit }
      if (line ~ /:$/) { print text; found = 1; exit }  # a list follows
      next
    }
    { if (text != "") exit }
    END { if (!found && text != "") print text }' "$1"
}

map() {
  local dir f name
  for dir in api compute compute/shaders server deploy tests/support tests/tools; do
    [ -d "$root/$dir" ] || continue
    echo
    echo "**$dir/**"
    echo
    for f in "$root/$dir"/*; do
      [ -f "$f" ] || continue
      name=$(basename "$f")
      case $name in
        *.cpp) [ -f "${f%.cpp}.hpp" ] && continue ;;
        *.hpp | *.comp | *.glsl | *.sh) ;;
        *) continue ;;
      esac
      printf -- '- `%s`: %s\n' "$name" "$(summary "$f")"
    done
  done
}

render_doc() {  # the doc with the map between the markers
  local table
  table=$(map)
  TABLE="$table" awk -v b="$begin" -v e="$end" '
    $0 == b { print; print ENVIRON["TABLE"]; skip = 1; next }
    $0 == e { skip = 0 }
    !skip' "$doc"
}

case ${1:-} in
  "") map ;;
  --write) tmp=$(mktemp "$doc.XXXXXX"); render_doc >"$tmp"; mv "$tmp" "$doc" ;;
  --check)
    if ! diff -u "$doc" <(render_doc) >/dev/null; then
      echo "docs/architecture.md: the file map is stale; run tests/tools/file_map.sh --write" >&2
      diff -u "$doc" <(render_doc) | head -40 >&2
      exit 1
    fi ;;
  *) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
