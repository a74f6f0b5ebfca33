#!/usr/bin/env bash
# A new user's fresh Debian 12 machine, on this one: a minimal Debian 12 root (debootstrap
# --variant=minbase, from the apt sources this machine uses), git installed in it (a new user clones
# first), the project cloned into it from this checkout's HEAD (commit first), and the two commands that
# README.md starts with run there as root, one after the other, exactly as README.md gives them. Nothing
# of this machine's installed packages reaches the root; scripts/setup.sh must install all of it.
#
#   scripts/fresh-root.sh [--keep]           (as root; 15-30 minutes on 2 cores)
#
# Prints each command's exit status, time and log, the log's last lines when it failed, and exits
# non-zero if either failed (2 when the root could not be made). The pristine root is made once and kept
# in $MRVS_FRESH_ROOT_DIR (default /var/tmp/mrvs-fresh-root); each run starts from a fresh copy of it,
# removed at the end unless --keep. The .deb files that apt downloads are kept in the same folder and
# shared between runs (only the download is saved: every package is installed anew each time). The
# mounts (proc, sys, dev) live in a mount namespace of this script's own and the processes in a PID
# namespace of its own, so that both go with it however it ends.
set -uo pipefail
keep=0
[ "${1:-}" = "--keep" ] && keep=1
top=$(git -C "$(dirname "$0")/.." rev-parse --show-toplevel) || { echo "fresh-root: not inside the project's checkout"; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "fresh-root: must run as root (debootstrap, chroot, mounts)"; exit 2; }
W=${MRVS_FRESH_ROOT_DIR:-/var/tmp/mrvs-fresh-root}
PRISTINE="$W/pristine" ROOT="$W/root" DEBS="$W/debs" LOGS="$W/logs"
mkdir -p "$W" "$DEBS/partial" "$LOGS"
exec 9>"$W/lock"  # one run at a time in $W (each one makes its root anew)
flock -n 9 || { echo "fresh-root: another run holds $W/lock"; exit 2; }

# The two commands, from README.md's first sh block (comments dropped).
mapfile -t commands < <(awk '/^```sh$/ {on = 1; next} on && /^```/ {exit} on' "$top/README.md" | sed 's/[[:space:]]*#.*$//' | grep -v '^[[:space:]]*$')
[ ${#commands[@]} -eq 2 ] || { echo "fresh-root: README.md's first sh block holds ${#commands[@]} commands, not 2"; exit 2; }

if [ ! -f "$PRISTINE/.done" ]; then
  if ! command -v debootstrap >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >"$LOGS/debootstrap-install.log" 2>&1 ||
      { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap; } >>"$LOGS/debootstrap-install.log" 2>&1 ||
      { echo "fresh-root: cannot install debootstrap ($LOGS/debootstrap-install.log)"; exit 2; }
  fi
  mirror=$(grep -h '^URIs:' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -1 | awk '{print $2}')
  [ -n "$mirror" ] || mirror=$(grep -h '^deb ' /etc/apt/sources.list 2>/dev/null | grep -v security | head -1 | awk '{print $2}')
  [ -n "$mirror" ] || { echo "fresh-root: no Debian mirror in this machine's apt sources"; exit 2; }
  rm -rf "$PRISTINE"
  mkdir -p "$PRISTINE"
  echo "fresh-root: debootstrap of a minimal Debian 12 root (once, kept in $PRISTINE) ..."
  debootstrap --variant=minbase bookworm "$PRISTINE" "$mirror" >"$LOGS/debootstrap.log" 2>&1 ||
    { echo "fresh-root: debootstrap failed ($LOGS/debootstrap.log)"; exit 2; }
  touch "$PRISTINE/.done"
fi

rm -rf "$ROOT" || { echo "fresh-root: cannot remove the last run's root $ROOT"; exit 2; }
cp -a "$PRISTINE" "$ROOT" || { echo "fresh-root: cannot copy the pristine root"; exit 2; }
# The apt sources of this machine (the update and security suites too, as a Debian 12 install has them).
if ls /etc/apt/sources.list.d/*.sources >/dev/null 2>&1; then
  rm -f "$ROOT/etc/apt/sources.list"
  cp /etc/apt/sources.list.d/*.sources "$ROOT/etc/apt/sources.list.d/"
elif [ -f /etc/apt/sources.list ]; then
  cp /etc/apt/sources.list "$ROOT/etc/apt/sources.list"
fi
cp /etc/resolv.conf "$ROOT/etc/resolv.conf" 2>/dev/null || true
git -c advice.detachedHead=false clone -q "$top" "$ROOT/root/project" || { echo "fresh-root: git clone failed"; exit 2; }
echo "fresh-root: $(git -C "$ROOT/root/project" log -1 --format='%h %s' | cut -c1-100)"

# Inside a mount namespace of its own: the root is a mount point (unshare -m in the tests needs one),
# proc, sys and dev as a machine has them, the shared .deb folder as apt's archive.
inner=$(cat <<'EOF'
set -uo pipefail
{ mount --make-rprivate / && mount --bind "$ROOT" "$ROOT" && mount -t proc proc "$ROOT/proc" &&
  mount --rbind /sys "$ROOT/sys" && mount --rbind /dev "$ROOT/dev" &&
  mount --bind "$DEBS" "$ROOT/var/cache/apt/archives"; } || { echo "fresh-root: cannot mount the root's file systems"; exit 2; }
chroot "$ROOT" bash -c 'apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq git ca-certificates' \
  >"$LOGS/git-install.log" 2>&1 || { echo "fresh-root: cannot install git in the root ($LOGS/git-install.log)"; exit 2; }
rc=0
i=0
for cmd in "${commands[@]}"; do
  i=$((i + 1))
  log="$LOGS/$i-$(echo "$cmd" | tr -c 'A-Za-z0-9._-' '_' | sed 's/_*$//').log"
  t0=$(date +%s)
  chroot "$ROOT" env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin TERM=dumb \
    LANG=C.UTF-8 bash -c "cd /root/project && $cmd" </dev/null >"$log" 2>&1
  r=$?
  echo "fresh-root: $cmd: exit $r in $(( $(date +%s) - t0 )) s (log: $log)"
  if [ $r -ne 0 ]; then
    rc=1
    tail -n 15 "$log" | sed 's/^/  | /'
  fi
  grep -E '^[0-9]+% tests passed, [0-9]+ tests failed out of [0-9]+' "$log" | sed 's/^/fresh-root: ctest: /' || true
done
exit $rc
EOF
)
export ROOT DEBS LOGS
rc=0
# A PID namespace too: whatever the commands leave running (a daemon of a test) ends with them.
# (unshare and the namespace's first process ignore SIGTERM and SIGINT: a stop of this script kills them.)
COMMANDS=$(printf '%s\n' "${commands[@]}") unshare --mount --pid --fork --kill-child bash -c \
  'mapfile -t commands <<<"$COMMANDS"; '"$inner" &
inner_pid=$!
trap 'pkill -KILL -P $inner_pid; kill -KILL $inner_pid 2>/dev/null; exit 130' TERM INT
wait $inner_pid || rc=$?
trap - TERM INT
if [ $keep -eq 0 ] && [ $rc -ne 2 ]; then
  rm -rf "$ROOT"
fi
case $rc in
  0) echo "fresh-root: both of README.md's commands exit 0 on a fresh Debian 12 root" ;;
  1) echo "fresh-root: FAILED: a command of README.md failed on a fresh Debian 12 root (logs in $LOGS)" ;;
  *) echo "fresh-root: FAILED: no fresh root could be made or run (exit $rc)" ;;
esac
exit $rc
