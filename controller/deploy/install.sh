#!/bin/sh
# darwin-deploy's installer. darwin-deploy copies it to the robot with the payload beside it and runs
#   sh install.sh [--dry-run] [--root DIR] [--prefix PATH] [--enable] [--start] [--write-default]
# POSIX sh only (the robot's /bin/sh may be an old dash or busybox). Every file of payload/root/ goes
# to the same path under the install root (DIR, default /); paths written inside the files are the
# robot's own (DIR is a DESTDIR). With --root other than /, nothing outside DIR is touched: udev,
# systemd and init are not called, and --enable only creates the links under DIR.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
root=/
prefix=/opt/darwin-walk
dry=0 enable=0 start=0 write_default=0
while [ $# -gt 0 ]; do
  case "$1" in
    --dry-run) dry=1 ;;
    --root) root=$2; shift ;;
    --prefix) prefix=$2; shift ;;
    --enable) enable=1 ;;
    --start) start=1 ;;
    --write-default) write_default=1 ;;
    *) echo "install.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
case "$root" in /*) ;; *) echo "install.sh: --root must be an absolute path" >&2; exit 2 ;; esac
R=${root%/}            # "" when installing to /
live=0
[ -z "$R" ] && live=1  # only then are udev, systemd and init told

say() { echo "install: $*"; }
act() {  # act DESCRIPTION COMMAND...: print in a dry run, else run
  d=$1; shift
  if [ $dry = 1 ]; then say "$d"; else "$@"; fi
}
mode_of() {
  case "$1" in
    */bin/*|etc/init.d/*) echo 755 ;;
    *) echo 644 ;;
  esac
}
put() {  # put SRC REL: copy to $R/REL through a temporary name (a running binary cannot be overwritten)
  dst="$R/$2"
  m=$(mode_of "$2")
  act "install -m $m $2 -> $dst" sh -c 'mkdir -p "$(dirname "$2")" && cp "$1" "$2.new.$$" && chmod "$3" "$2.new.$$" && mv -f "$2.new.$$" "$2"' \
    sh "$1" "$dst" "$m"
}
link() {  # link TARGET PATH
  act "ln -sfn $1 $R/$2" sh -c 'mkdir -p "$(dirname "$2")" && ln -sfn "$1" "$2"' sh "$1" "$R/$2"
}

# 1. Files (sorted, so a dry run lists them in a stable order).
(cd "$here/root" && find . -type f | sed 's|^\./||' | sort) >"$here/.files"
while read -r rel; do
  put "$here/root/$rel" "$rel"
done <"$here/.files"
if [ $write_default = 1 ] || [ ! -e "$R/etc/default/darwin-walk" ]; then
  put "$here/default-darwin-walk" etc/default/darwin-walk
else
  say "keeping $R/etc/default/darwin-walk (darwin-deploy --walk-args replaces it)"
fi
link "$prefix/bin/darwin-walk" usr/local/bin/darwin-walk
link "$prefix/bin/dxl" usr/local/bin/dxl

# 2. Start at boot.
systemd_live=0
[ $live = 1 ] && [ -d /run/systemd/system ] && command -v systemctl >/dev/null 2>&1 && systemd_live=1
if [ $enable = 1 ]; then
  if [ $live = 0 ] || [ $dry = 1 ]; then
    # What systemctl enable and update-rc.d defaults create; in a dry run on / the tools below do it.
    [ $live = 1 ] && say "if systemd runs: systemctl enable darwin-walk.service; otherwise update-rc.d darwin-walk defaults, or these links:"
    link /etc/systemd/system/darwin-walk.service etc/systemd/system/multi-user.target.wants/darwin-walk.service
    for l in 2 3 4 5; do link ../init.d/darwin-walk "etc/rc$l.d/S20darwin-walk"; done
    for l in 0 1 6; do link ../init.d/darwin-walk "etc/rc$l.d/K20darwin-walk"; done
  elif [ $systemd_live = 1 ]; then
    act "systemctl enable darwin-walk.service" systemctl enable darwin-walk.service
  elif command -v update-rc.d >/dev/null 2>&1; then
    act "update-rc.d darwin-walk defaults" update-rc.d darwin-walk defaults
  else
    for l in 2 3 4 5; do link ../init.d/darwin-walk "etc/rc$l.d/S20darwin-walk"; done
    for l in 0 1 6; do link ../init.d/darwin-walk "etc/rc$l.d/K20darwin-walk"; done
  fi
fi

# 3. Tell the running system (install root / only).
if [ $live = 1 ]; then
  if [ $dry = 1 ] || command -v udevadm >/dev/null 2>&1; then
    act "udevadm control --reload-rules" udevadm control --reload-rules
    act "udevadm trigger --action=add --subsystem-match=usb-serial --subsystem-match=tty" \
      udevadm trigger --action=add --subsystem-match=usb-serial --subsystem-match=tty
  else
    say "no udevadm: the rule applies from the next boot or replug"
  fi
  if [ $dry = 1 ]; then
    say "if systemd runs: systemctl daemon-reload"
  elif [ $systemd_live = 1 ]; then
    systemctl daemon-reload
  fi
  if [ $start = 1 ]; then
    if [ $dry = 1 ]; then
      say "if systemd runs: systemctl restart darwin-walk.service; otherwise /etc/init.d/darwin-walk restart"
    elif [ $systemd_live = 1 ]; then
      systemctl restart darwin-walk.service
    else
      /etc/init.d/darwin-walk restart
    fi
  fi
else
  say "install root is $root: udev, systemd and init left alone"
fi
rm -f "$here/.files"
[ $dry = 1 ] || say "done: $root"
