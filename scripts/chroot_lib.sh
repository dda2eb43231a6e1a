# Sourced by the scripts that run things in a Debian chroot kept under /var/cache/segrefine (trixie.sh,
# bare_bookworm.sh, old_glibc.sh), after they set root (the chroot dir). Mounts made by chroot_bind_system are undone when the
# script exits.
[ "$(id -u)" -eq 0 ] || { echo "$(basename "$0"): needs root (debootstrap, chroot, mount)" >&2; exit 2; }
chroot_started=$(date +%s)
log() { echo "$(basename "$0") [$(($(date +%s) - chroot_started)) s]: $*"; }

# The Debian mirror this machine's apt uses (deb822 .sources or one-line .list), else deb.debian.org.
debian_mirror() {
  local mirror
  mirror=$(grep -hE '^URIs:' /etc/apt/sources.list.d/*.sources 2>/dev/null | awk '{print $2}' \
    | grep -m1 '/debian/\?$' || true)
  [ -n "$mirror" ] || mirror=$(grep -hE '^deb ' /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null \
    | awk '{print $2}' | grep -m1 '/debian/\?$' || true)
  echo "${mirror:-http://deb.debian.org/debian}"
}

chroot_create() {  # chroot_create SUITE: debootstrap --variant=minbase into $root, once (reused when complete)
  if [ -x "$root/usr/bin/apt-get" ] && [ -e "$root/.segrefine-debootstrap-done" ]; then
    log "reusing $root"
    return 0
  fi
  local mirror
  mirror=$(debian_mirror)
  log "debootstrap --variant=minbase $1 $root $mirror"
  rm -rf "$root"
  mkdir -p "$root"
  debootstrap --variant=minbase "$1" "$root" "$mirror" >"$root.debootstrap.log" 2>&1 \
    || { tail -20 "$root.debootstrap.log" >&2; exit 1; }
  touch "$root/.segrefine-debootstrap-done"
  log "debootstrap done"
}

chroot_mounts=()
chroot_unmount() {
  for ((i = ${#chroot_mounts[@]} - 1; i >= 0; i--)); do umount -l "${chroot_mounts[i]}" 2>/dev/null || true; done
}
trap chroot_unmount EXIT
chroot_bind() {
  mountpoint -q "$root$1" && return 0
  mkdir -p "$root$1"
  mount --bind "$1" "$root$1"
  chroot_mounts+=("$root$1")
}
chroot_bind_system() {  # /proc, /dev, /sys and the host's DNS, for apt and the programs run inside
  chroot_bind /proc
  chroot_bind /dev
  chroot_bind /dev/pts
  chroot_bind /sys
  cp -L /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
  [ -e "$root/etc/mtab" ] || ln -s /proc/self/mounts "$root/etc/mtab"
}

chroot_unpack() {  # chroot_unpack ZIP DIR: the files of ZIP, and nothing else, in $root/DIR
  rm -rf "$root$2"
  mkdir -p "$root$2"
  unzip -q "$1" -d "$root$2"
}

in_chroot() { chroot "$root" /usr/bin/env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 "$@"; }

chroot_install() {  # chroot_install PACKAGE...: apt-get install them (without recommends) unless the list is unchanged
  local wanted="$*"
  [ "$(cat "$root/.segrefine-packages" 2>/dev/null)" = "$wanted" ] && return 0
  log "apt-get install $wanted"
  in_chroot apt-get update -q >/dev/null
  in_chroot env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "$@" \
    >"$root.apt.log" 2>&1 || { tail -30 "$root.apt.log" >&2; exit 1; }
  in_chroot apt-get clean
  echo "$wanted" >"$root/.segrefine-packages"
  log "packages installed"
}
