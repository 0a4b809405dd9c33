#!/usr/bin/env bash
# The cross toolchains the packager needs (sourced after venv.sh by run.sh and test.sh):
# Debian's rustc-web with its std source and mingw-w64 for win64, and cargo-zigbuild with
# zig (PyPI, in .venv) for linux64 and aarch64-linux against glibc 2.17, and LLVM 22's
# ld64.lld and llvm-lipo for macOS (with zig's libSystem stub; no SDK). With the argument
# "test", also Wine, which runs the win64 build in the tests, and the aarch64 cross gcc and
# qemu-user-static, which build and run the C importer on the aarch64 build. Argument:
# build or test.
# The host Rust toolchain rust-toolchain.toml names: the machine's stable one when that is
# the same version (linked under the version's name, nothing downloaded), else from rustup.
host_rust="$(sed -n 's/^channel = "\(.*\)"$/\1/p' "$(dirname "${BASH_SOURCE[0]}")/../rust-toolchain.toml")"
# A link made earlier follows the stable toolchain: after `rustup update` it would silently be
# another compiler. Such a link is dropped (and made again, or the version installed).
linked="$(rustup toolchain list -v | sed -n "s/^\($host_rust-[^ ]*\).*/\1/p" | head -n1)"
if [ -n "$linked" ] && ! rustup run "$linked" rustc --version | grep -q "^rustc $host_rust "; then
  echo "== $linked is no longer rustc $host_rust (a link to an updated stable): removing it"
  rm -f "$(rustup run stable rustc --print sysroot | xargs dirname)/$linked"
fi
if ! rustup toolchain list | grep -q "^$host_rust-"; then
  stable_dir="$(rustup run stable rustc --print sysroot)"
  if "$stable_dir/bin/rustc" --version | grep -q "^rustc $host_rust "; then
    echo "== linking the stable toolchain as $host_rust (rust-toolchain.toml)"
    ln -s "$stable_dir" "$(dirname "$stable_dir")/$host_rust-$("$stable_dir/bin/rustc" -vV | sed -n 's/^host: //p')"
  else
    echo "== installing Rust $host_rust (rust-toolchain.toml)"
    rustup toolchain install "$host_rust" --profile minimal --component clippy,rustfmt
  fi
fi
missing=()
# The firmware (docs/firmware.md): the Arm bare-metal gcc with newlib (semihosting) and the
# emulated board, qemu's mps2-an386.
wanted=(rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 lld-22 llvm-22
        gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm)
[ "${1:-}" = test ] && wanted+=(wine64 gcc-aarch64-linux-gnu qemu-user-static)
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing ${missing[*]}"
  sudo=""; [ "$(id -u)" = 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi
# The firmware library's target, for the host toolchain (where that is a link to the stable
# toolchain, rustup adds it there).
firmware_target=thumbv7em-none-eabihf
if [ ! -d "$(rustup run "$host_rust" rustc --print sysroot)/lib/rustlib/$firmware_target" ]; then
  echo "== adding the Rust target $firmware_target"
  rustup target add --toolchain "$host_rust" "$firmware_target" 2>/dev/null ||
    rustup target add --toolchain stable "$firmware_target"
fi
# cargo-zigbuild and `python3 -m ziglang` from the venv.
PATH="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/.venv/bin:$PATH"
export PATH
