#!/usr/bin/env bash
# Removes what Fast DDS's shared-memory transport left in /dev/shm for the given DDS domains:
#
#   deploy/dds/clean_shm.sh DOMAIN...
#
# `fastdds shm clean` removes the zombie ports it recognises, but a process killed with SIGKILL
# also leaves port segments it only wrote to (`fastrtps_port<N>` and `sem.fastrtps_port<N>_mutex`,
# without the `_el` lock file the tool looks for). Here a port of one of the domains (N from
# 7400 + 250 * DOMAIN, 250 of them) loses all its files (segment, `_el`/`_sl` locks, mutex) when
# no running process has any of them open or mapped; a port in use keeps every file. Other
# domains are left alone, so tests on their own domains can run at the same time.
set -uo pipefail

if [ "$#" -eq 0 ]; then
    echo "usage: $0 DOMAIN..." >&2
    exit 2
fi
fastdds shm clean >/dev/null 2>&1 || true

# Every /dev/shm file a process has open or mapped, once.
in_use=$(
    {
        cat /proc/[0-9]*/maps 2>/dev/null | awk '$6 ~ /^\/dev\/shm\// {print $6}'
        find /proc/[0-9]*/fd -type l -lname '/dev/shm/*' -printf '%l\n' 2>/dev/null
    } | sort -u
)
is_in_use() { grep -qxF "$1" <<<"$in_use"; }

status=0
for domain in "$@"; do
    if ! [[ "$domain" =~ ^(0|[1-9][0-9]{0,2})$ ]] || [ "$domain" -gt 232 ]; then
        echo "clean_shm: '$domain' is not a DDS domain id (0-232)" >&2
        status=2
        continue
    fi
    first=$((7400 + 250 * domain))
    ports=()
    for file in /dev/shm/fastrtps_port* /dev/shm/sem.fastrtps_port*; do
        [ -e "$file" ] || continue
        name=${file##*/}
        port=${name#sem.}
        port=${port#fastrtps_port}
        port=${port%%_*}
        [[ "$port" =~ ^[1-9][0-9]{0,4}$ ]] || continue
        if [ "$port" -ge "$first" ] && [ "$port" -lt $((first + 250)) ]; then
            ports+=("$port")
        fi
    done
    for port in $(printf '%s\n' "${ports[@]}" | sort -u); do
        files=("/dev/shm/fastrtps_port$port" "/dev/shm/fastrtps_port${port}_el"
            "/dev/shm/fastrtps_port${port}_sl" "/dev/shm/sem.fastrtps_port${port}_mutex")
        used=0
        for file in "${files[@]}"; do
            if is_in_use "$file"; then
                used=1
            fi
        done
        if [ "$used" = 0 ]; then
            rm -f "${files[@]}"
        fi
    done
done
exit "$status"
