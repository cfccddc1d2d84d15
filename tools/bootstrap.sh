#!/usr/bin/env bash
# Set up a fresh machine for radreg: the Debian packages the build, the tests
# and the vcan VM need, and a Python virtual environment (.venv) from the
# pinned tools/requirements.txt. Idempotent: installs only what is missing.
#
#   tools/bootstrap.sh            # packages + venv
#   RADREG_NO_APT=1 tools/bootstrap.sh   # skip apt (packages already present)
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)

apt_packages=(
    cmake ninja-build pkg-config gcc clang gcc-multilib
    gcc-arm-none-eabi libnewlib-arm-none-eabi binutils
    check libsubunit-dev libinih-dev libsocketcan-dev libsystemd-dev
    libclang-rt-14-dev
    python3-venv
    qemu-system-x86 qemu-system-arm busybox-static cpio can-utils iproute2
    doxygen
    groff-base
)

if [ "${RADREG_NO_APT:-0}" != 1 ]; then
    missing=()
    for p in "${apt_packages[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    # tools/vcan/run-on-vcan downloads a Debian kernel with apt: it needs the
    # package lists even when every package is already installed.
    lists_empty=1
    ls /var/lib/apt/lists/*_Packages >/dev/null 2>&1 && lists_empty=0
    if [ ${#missing[@]} -gt 0 ] || [ $lists_empty = 1 ]; then
        [ ${#missing[@]} -gt 0 ] && echo "bootstrap: installing ${missing[*]}" >&2
        sudo_cmd=()
        [ "$(id -u)" = 0 ] || sudo_cmd=(sudo)
        "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
        if [ ${#missing[@]} -gt 0 ]; then
            "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
                --no-install-recommends "${missing[@]}" >/dev/null
        fi
    fi
fi

venv="$top/.venv"
req="$top/tools/requirements.txt"
stamp="$venv/.requirements.sha256"
want=$(cat "$req" "$top/tools/pyproject.toml" | sha256sum | cut -d' ' -f1)
if [ ! -x "$venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "bootstrap: creating Python environment in $venv" >&2
    python3 -m venv "$venv"
    "$venv/bin/python" -m pip install -q -r "$req"
    "$venv/bin/python" -m pip install -q --no-deps -e "$top/tools"
    echo "$want" > "$stamp"
fi
