#!/usr/bin/env bash
# Scale benchmark of `motionstyle train` (issue 15, item 4): replicates a labelled data set ×1, ×10, ×40 (symlinks to
# the real motion files under distinct names, never copies), trains on each size with the README's train flags, and
# prints wall time and peak memory per size with the ratios to ×1 (the target: ×10 data ≤ 13× time).
#
#   benches/scale.sh                    # sizes 1,10,40 (×40 may take over 20 minutes today)
#   benches/scale.sh --sizes 1,10       # only ×1 and ×10
#   benches/scale.sh --data DIR --filter subset=dataset-2 --filter content=walk --styles a,b,c --neutral a --keep
#   benches/scale.sh --bin target/release/motionstyle   # an already built CLI instead of `cargo build --release`
#
# Defaults: the shared Bandai data (../shared/data/bandai-namco beside the repository), dataset-2 walks, styles
# normal,youthful,elderly,active,exhausted, neutral normal. Only the rows that pass the filters and have one of the
# styles are replicated (the takes `train` learns from); replica K lists every selected take as `xK/<file>` (a
# symlink to DIR/<file>), its other columns unchanged.
# Peak memory comes from `/usr/bin/time -v` (GNU time); without it the table says n/a. The labels table is read as
# plain comma-separated values with a header (no quoted fields), as the Bandai table is.
# Timings on a shared 2-core machine move ±30-50 % between runs: compare the ratios of one run.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
data="$root/../shared/data/bandai-namco"
sizes=1,10,40
filters=()
styles=normal,youthful,elderly,active,exhausted
neutral=normal
keep=0
bin=""

usage() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
    case "$1" in
        --sizes) sizes=$2; shift 2 ;;
        --data) data=$2; shift 2 ;;
        --filter) filters+=("$2"); shift 2 ;;
        --styles) styles=$2; shift 2 ;;
        --neutral) neutral=$2; shift 2 ;;
        --keep) keep=1; shift ;;
        --bin) bin=$2; shift 2 ;;
        -h|--help) usage; exit 0 ;;
        *) echo "scale.sh: unknown argument \`$1\` (see --help)" >&2; exit 2 ;;
    esac
done
[ ${#filters[@]} -gt 0 ] || filters=(subset=dataset-2 content=walk)
case "$sizes" in
    ''|*[!0-9,]*|,*|*,|*,,*) echo "scale.sh: --sizes takes positive integers separated by commas, got \`$sizes\`" >&2; exit 2 ;;
esac
if [ ! -f "$data/labels.csv" ]; then
    echo "skipping: $data is absent (the shared Bandai data)" >&2
    exit 0
fi
data=$(cd "$data" && pwd)

if [ -z "$bin" ]; then
    echo "building the release CLI..." >&2
    (cd "$root" && cargo build --release -p motionstyle-cli --quiet)
    bin="${CARGO_TARGET_DIR:-$root/target}/release/motionstyle"
fi
[ -x "$bin" ] || { echo "scale.sh: no binary at $bin" >&2; exit 1; }

gnu_time=""
if [ -x /usr/bin/time ] && /usr/bin/time -v true >/dev/null 2>&1; then
    gnu_time=/usr/bin/time
else
    echo "note: /usr/bin/time -v is unavailable: wall time from bash's \`time\`, peak memory n/a" >&2
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/motionstyle-scale.XXXXXX")
if [ "$keep" = 1 ]; then
    echo "keeping $work" >&2
else
    trap 'rm -rf "$work"' EXIT
fi

# The selected rows, as `file<TAB>whole row`: the header names the columns, each filter COL=VALUE must hold.
filter_spec=$(printf '%s\n' "${filters[@]}")
selected="$work/selected.tsv"
awk -F, -v spec="$filter_spec" -v styles="$styles" -v neutral="$neutral" '
    NR == 1 {
        header = $0
        for (i = 1; i <= NF; i++) col[$i] = i
        if (!("file" in col)) { print "scale.sh: the labels table has no `file` column" > "/dev/stderr"; exit 1 }
        n = split(spec, fs, "\n")
        for (k = 1; k <= n; k++) {
            eq = index(fs[k], "=")
            name = substr(fs[k], 1, eq - 1)
            if (eq == 0 || !(name in col)) { print "scale.sh: bad filter `" fs[k] "` (no such column)" > "/dev/stderr"; exit 1 }
            fcol[k] = col[name]; fval[k] = substr(fs[k], eq + 1)
        }
        if (styles != "" && !("style" in col)) { print "scale.sh: the labels table has no `style` column" > "/dev/stderr"; exit 1 }
        ns = split(styles, ss, ","); for (k = 1; k <= ns; k++) keepStyle[ss[k]] = 1
        if (neutral != "") keepStyle[neutral] = 1
        print header > (out ".header")
        fileCol = col["file"]
        next
    }
    {
        for (k = 1; k <= n; k++) if ($fcol[k] != fval[k]) next
        if (ns > 0 && !($col["style"] in keepStyle)) next
        print fileCol "\t" $0
    }' out="$selected" "$data/labels.csv" > "$selected"
takes=$(wc -l < "$selected")
[ "$takes" -gt 0 ] || { echo "scale.sh: no take of $data/labels.csv passes ${filters[*]}" >&2; exit 1; }

filter_args=()
for f in "${filters[@]}"; do filter_args+=(--filter "$f"); done

# The selected files (relative to the data folder) and their folders, once.
file_col=$(head -n1 "$selected" | cut -f1)
cut -f2- "$selected" | awk -F, -v c="$file_col" '{ print $c }' > "$work/files.txt"
while IFS= read -r file; do dirname "$file"; done < "$work/files.txt" | sort -u > "$work/dirs.txt"

# Builds size k: k replicas of every selected take, as symlinks under distinct names, and their labels table.
replicate() {
    local k=$1 dir=$2 r d file
    mkdir -p "$dir"
    cp "$selected.header" "$dir/labels.csv"
    for r in $(seq -f '%03g' 1 "$k"); do
        awk -F'\t' -v r="x$r" '{
            c = $1; row = substr($0, length($1) + 2)
            n = split(row, v, ","); v[c] = r "/" v[c]; line = v[1]
            for (i = 2; i <= n; i++) line = line "," v[i]
            print line
        }' "$selected" >> "$dir/labels.csv"
        while IFS= read -r d; do mkdir -p "$dir/x$r/$d"; done < "$work/dirs.txt"
        while IFS= read -r file; do ln -s "$data/$file" "$dir/x$r/$file"; done < "$work/files.txt"
    done
}

declare -a res_size res_takes res_wall res_rss res_status
IFS=, read -r -a size_list <<< "$sizes"
for k in "${size_list[@]}"; do
    dir="$work/x$k"
    replicate "$k" "$dir"
    n=$((takes * k))
    echo "×$k: $n takes, training..." >&2
    status=ok
    TIMEFORMAT=%R
    if [ -n "$gnu_time" ]; then
        { time "$gnu_time" -v -o "$dir/time.txt" "$bin" train --data "$dir" "${filter_args[@]}" \
            --styles "$styles" --neutral "$neutral" -o "$dir/model.json" > "$dir/train.log" 2>&1; } \
            2> "$dir/wall.txt" || status=failed
        rss_kb=$(awk -F': ' '/Maximum resident set size/ { print $2 }' "$dir/time.txt")
        rss=$(awk -v kb="${rss_kb:-0}" 'BEGIN { printf "%.0f", kb / 1024 }')
    else
        { time "$bin" train --data "$dir" "${filter_args[@]}" \
            --styles "$styles" --neutral "$neutral" -o "$dir/model.json" > "$dir/train.log" 2>&1; } \
            2> "$dir/wall.txt" || status=failed
        rss=n/a
    fi
    if [ "$status" != ok ]; then
        echo "×$k failed; the end of its log:" >&2
        tail -n 5 "$dir/train.log" >&2
    fi
    res_size+=("$k"); res_takes+=("$n"); res_wall+=("$(tail -n1 "$dir/wall.txt")"); res_rss+=("$rss")
    echo "×$k: $status, ${res_wall[-1]} s, peak RSS $rss MB" >&2
    res_status+=("$status")
    [ "$keep" = 1 ] || rm -rf "$dir"
done

# The table, with ratios to ×1 when ×1 ran.
base_wall="" base_rss=""
for i in "${!res_size[@]}"; do
    if [ "${res_size[$i]}" = 1 ] && [ "${res_status[$i]}" = ok ]; then
        base_wall=${res_wall[$i]} base_rss=${res_rss[$i]}
    fi
done
echo
echo "motionstyle train, $takes takes of $data (${filters[*]}) replicated; styles $styles, neutral $neutral"
printf '%-6s %7s %10s %13s %10s %9s %s\n' size takes wall_s peak_rss_MB time/x1 rss/x1 status
for i in "${!res_size[@]}"; do
    tr=- mr=-
    if [ -n "$base_wall" ] && [ "${res_status[$i]}" = ok ]; then
        tr=$(awk -v a="${res_wall[$i]}" -v b="$base_wall" 'BEGIN { printf "%.2f", a / b }')
        if [ "$base_rss" != n/a ]; then
            mr=$(awk -v a="${res_rss[$i]}" -v b="$base_rss" 'BEGIN { printf "%.2f", a / b }')
        fi
    fi
    printf '%-6s %7s %10s %13s %10s %9s %s\n' "x${res_size[$i]}" "${res_takes[$i]}" "${res_wall[$i]}" \
        "${res_rss[$i]}" "$tr" "$mr" "${res_status[$i]}"
done
echo "(the target: x10 time/x1 <= 13; timings on a shared machine are noisy, compare ratios of one run)"
