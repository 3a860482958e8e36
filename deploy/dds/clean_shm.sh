#!/usr/bin/env bash
# Removes what Fast DDS's shared-memory transport left in /dev/shm for the given DDS domains,
# once their processes are gone:
#
#   deploy/dds/clean_shm.sh DOMAIN...
#
# `fastdds shm clean` removes the zombie ports it recognises, but a process killed with SIGKILL
# also leaves port segments it only wrote to (`fastrtps_port<N>` and `sem.fastrtps_port<N>_mutex`,
# without the `_el` lock file the tool looks for). Those of a domain's ports (N from
# 7400 + 250 * DOMAIN, 250 of them) that no running process maps are removed here; other domains
# are left alone, so tests on their own domains can run at the same time.
set -uo pipefail

if [ "$#" -eq 0 ]; then
    echo "usage: $0 DOMAIN..." >&2
    exit 2
fi
fastdds shm clean >/dev/null 2>&1 || true
status=0
for domain in "$@"; do
    if ! [[ "$domain" =~ ^[0-9]+$ ]] || [ "$domain" -gt 232 ]; then
        echo "clean_shm: '$domain' is not a DDS domain id (0-232)" >&2
        status=2
        continue
    fi
    first=$((7400 + 250 * domain))
    for file in /dev/shm/fastrtps_port* /dev/shm/sem.fastrtps_port*; do
        [ -e "$file" ] || continue
        name=${file##*/}
        port=${name#sem.}
        port=${port#fastrtps_port}
        port=${port%%_*}
        [[ "$port" =~ ^[0-9]+$ ]] || continue
        if [ "$port" -lt "$first" ] || [ "$port" -ge $((first + 250)) ]; then
            continue
        fi
        # Still mapped by a live process (a participant of this domain that runs): keep it.
        if grep -qsF "$file" /proc/[0-9]*/maps; then
            continue
        fi
        rm -f "$file"
    done
done
exit "$status"
