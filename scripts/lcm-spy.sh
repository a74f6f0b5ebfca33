#!/usr/bin/env bash
# lcm-spy with the project's LCM types: the channel table, and a field view (with plots) of each message
# when a channel is double-clicked.
#   scripts/lcm-spy.sh [--join PID] [--lcm-url URL]
#     --join PID     run inside the network namespace of process PID (the mrvs_run of a run started with
#                    scripts/netns.sh), through scripts/netns.sh --join
#     --lcm-url URL  the run's LCM URL (default: LCM's own, udpm://239.255.76.67:7667?ttl=0)
# Needs a display (DISPLAY), a Java runtime with its GUI libraries (default-jre), liblcm-java,
# libjchart2d-java (scripts/setup.sh installs them) and the jar of the project's types, which the build
# makes (build/release/lcmtypes/mrvs_lcmtypes.jar). /usr/bin/lcm-spy itself does not start on Java 17
# (-Xincgc) and leaves out what jchart2d needs.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
die() { echo "lcm-spy.sh: error: $*" >&2; exit 2; }
usage() { die "$* (usage: scripts/lcm-spy.sh [--join PID] [--lcm-url URL])"; }

join=""
url=""
while [ $# -gt 0 ]; do
  case "$1" in
    --join)
      [ $# -ge 2 ] || usage "--join needs a PID"
      join=$2; shift 2 ;;
    --lcm-url|-l)
      { [ $# -ge 2 ] && [ -n "$2" ]; } || usage "$1 needs a URL"
      url=$2; shift 2 ;;
    --lcm-url=*)
      url=${1#--lcm-url=}; shift
      [ -n "$url" ] || usage "--lcm-url= needs a URL" ;;
    -h|--help)
      sed -n '2,11s/^# \{0,1\}//p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *)
      # lcm-spy (LCM 1.3.1) takes nothing else; it would print its usage and exit 1.
      usage "unknown argument '$1'" ;;
  esac
done
if [ -n "$join" ]; then
  [[ "$join" =~ ^[0-9]+$ ]] || usage "--join wants a process id, not '$join'"
  [ -e "/proc/$join/ns/net" ] || die "--join $join: no such process"
fi

# The jars. The field view's plots need jchart2d, and jchart2d needs jide-oss and xmlgraphics-commons,
# which its manifest's Class-Path names: they are checked here, not put on -cp, because lcm-spy loads every
# class of every -cp jar to look for LCM types, and those two jars' optional classes fail to load noisily.
[ -f /usr/share/java/lcm.jar ] || die "/usr/share/java/lcm.jar missing: run scripts/setup.sh (it installs liblcm-java)"
types=""
for j in "$root/build/release/lcmtypes/mrvs_lcmtypes.jar" "$root"/build/*/lcmtypes/mrvs_lcmtypes.jar; do
  if [ -f "$j" ]; then types=$j; break; fi
done
[ -n "$types" ] || die "no mrvs_lcmtypes.jar under $root/build/*/lcmtypes: build the project first (cmake --preset release && cmake --build --preset release)"
cp="/usr/share/java/lcm.jar:$types"
for j in jchart2d jide-oss xmlgraphics-commons; do
  [ -f "/usr/share/java/$j.jar" ] || die "/usr/share/java/$j.jar missing: run scripts/setup.sh (it installs libjchart2d-java)"
done
cp="$cp:/usr/share/java/jchart2d.jar"

java=$(command -v java) || die "no java on PATH: run scripts/setup.sh (it installs default-jre)"
jhome=$(dirname "$(dirname "$(readlink -f "$java")")")
[ -f "$jhome/lib/libawt_xawt.so" ] || die "$jhome is a headless Java runtime (no lib/libawt_xawt.so): install default-jre (scripts/setup.sh)"
[ -n "${DISPLAY:-}" ] || die "DISPLAY is not set: lcm-spy needs an X display"

cmd=("$java" -Djava.net.preferIPv4Stack=true -Xmx256m -ea -cp "$cp" lcm.spy.Spy)
if [ -n "$url" ]; then cmd+=("--lcm-url=$url"); fi
if [ -n "$join" ]; then
  exec "$root/scripts/netns.sh" --join "$join" "${cmd[@]}"
fi
exec "${cmd[@]}"
