# Shared settings of the kernel-VM harness (sourced by the other scripts in scripts/vm/).
#
# The kernel, its headers and the out-of-tree modules are cached outside any build tree, so that
# reruns, other build directories and CI on the same machine reuse them:
#   ${VERGENCE_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/vergence/vm}/<ABI>/
#       deb/            the downloaded .deb packages
#       kroot/          the unpacked linux-image package (boot/vmlinuz-<ABI>, lib/modules/<ABI>)
#       complete        written last: the entry is usable
vm_cache_root() {
  echo "${VERGENCE_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/vergence/vm}"
}

vm_log() { echo "vm: $*" >&2; }
vm_die() {
  echo "vm: error: $*" >&2
  exit 1
}

# The kernel ABI to use: $VERGENCE_VM_KERNEL if set, else the newest one already in the cache
# (so an archive update never forces a cold download in the middle of CI), else the newest
# 6.1 bookworm kernel the apt archive offers.
vm_pick_abi() {
  if [ -n "${VERGENCE_VM_KERNEL:-}" ]; then
    echo "$VERGENCE_VM_KERNEL"
    return
  fi
  local root cached
  root=$(vm_cache_root)
  if [ -d "$root" ]; then
    cached=$(find "$root" -mindepth 2 -maxdepth 2 -name complete -printf '%h\n' 2>/dev/null |
      xargs -r -n1 basename | sort -V | tail -n1)
    if [ -n "$cached" ]; then
      echo "$cached"
      return
    fi
  fi
  apt-cache search --names-only '^linux-image-6\.1\.0-[0-9]+-amd64-unsigned$' |
    cut -d' ' -f1 | sort -V | tail -n1 | sed 's/^linux-image-//; s/-unsigned$//'
}
