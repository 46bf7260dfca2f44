#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs the attituded .deb on this machine (root), checks the installed layout,
# conffile, dependencies, user, units, man pages, config and Python client, then purges
# it and checks that nothing is left but what Debian policy keeps (the system user and
# group).
# Usage: install_test.sh attituded_<version>_<arch>.deb
#
# A stage test of tools/ci/package.sh (which builds the .deb and runs this), not a CTest
# test: it installs and purges a package on the machine, so it runs only in that stage.
set -u
deb=$(realpath "$1")
fail=0
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }

if [ "$(id -u)" -ne 0 ]; then echo "FAIL: install_test.sh must run as root (it installs a package)"; exit 1; fi
version=$(dpkg-deb -f "$deb" Version)
if dpkg-query -W -f='${Status}' attituded 2>/dev/null | grep -q "ok installed"; then
  echo "note: attituded was installed; purging it first"; dpkg --purge attituded >/dev/null
fi
user_before=$(getent passwd attituded || true)

# --- install (apt resolves the shlibdeps dependencies) ---------------------------------
if ! DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$deb" >/tmp/att-install.log 2>&1; then
  echo "FAIL: apt-get install $deb:"; cat /tmp/att-install.log; exit 1
fi
ok "installed $(basename "$deb")"

# --- layout: the expected files, and nothing outside the package's places -------------
list=$(dpkg -L attituded)
for f in /usr/sbin/attituded /usr/bin/attitudectl \
         /usr/lib/systemd/system/attituded.service /usr/lib/systemd/system/attituded.socket \
         /usr/lib/sysusers.d/attituded.conf /usr/lib/tmpfiles.d/attituded.conf \
         /etc/attituded/attituded.toml /usr/share/attituded/attituded.dbc \
         /usr/share/doc/attituded/socket-protocol.md /usr/share/doc/attituded/attituded.dbc \
         /usr/share/doc/attituded/mavlink.md /usr/share/doc/attituded/j1939.md \
         /usr/share/doc/attituded/copyright /usr/share/doc/attituded/changelog.gz \
         /usr/share/man/man8/attituded.8.gz /usr/share/man/man1/attitudectl.1.gz \
         /usr/share/man/man5/attituded.toml.5.gz /usr/share/man/man3/attituded_client.3.gz \
         /usr/lib/python3/dist-packages/attituded_client/__init__.py; do
  grep -qx "$f" <<<"$list" && [ -e "$f" ] || bad "dpkg -L lacks $f"
done
stray=$(grep -v -E '^(/\.|/usr|/usr/(bin|sbin|lib|share)|/usr/share/doc|/usr/lib/systemd|/usr/lib/python3(/dist-packages)?|/etc)$' <<<"$list" |
        grep -v -E '^(/usr/sbin/attituded|/usr/bin/attitudectl|/usr/lib/systemd/system(/attituded\.(service|socket))?|/usr/lib/(sysusers|tmpfiles)\.d(/attituded\.conf)?|/usr/lib/python3/dist-packages/attituded_client(/__init__\.py)?|/etc/attituded(/attituded\.toml)?|/usr/share/(attituded|doc/attituded|man(/man[1358])?)(/.*)?)$' || true)
check "dpkg -L: $(wc -l <<<"$list") paths, all in the expected places${stray:+ (stray: $stray)}" "[ -z \"\$stray\" ]"
check "/etc/attituded/attituded.toml is a conffile" \
  "dpkg-query -W -f='\${Conffiles}' attituded | grep -q '^ /etc/attituded/attituded.toml '"

# --- dependencies: every library the binaries load comes from a declared package -------
depends=$(dpkg-query -W -f='${Depends}' attituded)
names=$(tr ',|' '\n\n' <<<"$depends" | sed 's/^ *//; s/ .*//')   # package names only
dep_fail=0
for bin in /usr/sbin/attituded /usr/bin/attitudectl; do
  for lib in $(objdump -p "$bin" | awk '/NEEDED/ { print $2 }'); do
    path=$(ldconfig -p | awk -v l="$lib" '$1 == l && /x86-64|64bit/ { print $NF; exit }')
    [ -n "$path" ] || path=$(ldconfig -p | awk -v l="$lib" '$1 == l { print $NF; exit }')
    pkg=$(dpkg -S "$(realpath "$path")" 2>/dev/null | head -1 | cut -d: -f1)
    [ -z "$pkg" ] && pkg=$(dpkg -S "$path" 2>/dev/null | head -1 | cut -d: -f1)
    grep -qxF "$pkg" <<<"$names" || { bad "$bin needs $lib ($pkg), not in Depends: $depends"; dep_fail=1; }
  done
done
[ $dep_fail -eq 0 ] && ok "Depends (from dpkg-shlibdeps) covers every NEEDED library: $depends"

# --- user, group and directories from sysusers and tmpfiles --------------------------
pw=$(getent passwd attituded || true)
check "user attituded (home /var/lib/attituded, shell nologin)" \
  "[ \"\$(cut -d: -f6,7 <<<\"\$pw\")\" = /var/lib/attituded:/usr/sbin/nologin ]"
check "attituded is in group i2c" "id -nG attituded | tr ' ' '\n' | grep -qx i2c"
check "attituded is in group gpio" "id -nG attituded | tr ' ' '\n' | grep -qx gpio"
check "/var/lib/attituded is attituded:attituded 750" \
  "[ \"\$(stat -c '%U:%G %a' /var/lib/attituded)\" = 'attituded:attituded 750' ]"

# --- units, man pages, config ----------------------------------------------------------
out=$(systemd-analyze verify /usr/lib/systemd/system/attituded.service /usr/lib/systemd/system/attituded.socket 2>&1)
check "systemd-analyze verify on the installed units${out:+: $out}" "[ -z \"\$out\" ]"
check "installed units document man:attituded(8)" \
  "grep -q '^Documentation=.*man:attituded(8)' /usr/lib/systemd/system/attituded.service"
for page in attituded.8 attitudectl.1 attituded.toml.5 attituded_client.3; do
  check "man -w finds $page" "[ \"\$(man -w ${page##*.} ${page%.*} 2>/dev/null)\" = /usr/share/man/man${page##*.}/$page.gz ]"
done
out=$(attituded --check-config 2>&1); rc=$?
check "attituded --check-config accepts the shipped config ($out)" \
  "[ $rc -eq 0 ] && [ \"\$out\" = '/etc/attituded/attituded.toml: OK' ]"
check "attituded --version is the package's ($version)" "attituded --version | grep -qw '$version'"
check "attitudectl --version is the package's" "attitudectl --version | grep -qw '$version'"

# --- the Python client: Debian's python3 finds it, postinst byte-compiled it ----------
pydir=/usr/lib/python3/dist-packages/attituded_client
check "dpkg -L has no bytecode (sources only, Debian Python policy)" "! grep -q -E '\.py[co]$|__pycache__' <<<\"\$list\""
# Debian's interpreter (the package's), not a python3 earlier on PATH (pyenv on CI).
out=$(cd / && /usr/bin/python3 -I -c 'import attituded_client as a; print(a.__file__, a.SUPPORTED_PROTOS)' 2>&1)
check "python3 imports attituded_client from $pydir ($out)" "[ \"\$out\" = '$pydir/__init__.py (1,)' ]"
check "postinst byte-compiled it (py3compile)" \
  "ls $pydir/__pycache__/__init__.cpython-*.pyc >/dev/null 2>&1"
out=$(cd / && /usr/bin/python3 -I -c 'import attituded_client as a
try:
    a.Client("/nonexistent/attituded.sock")
except a.ConnectionFailed as e:
    print(e)' 2>&1)
check "the installed client reports a missing daemon ($out)" "grep -q 'is attituded running?' <<<\"\$out\""

# --- purge: nothing left but the system user (Debian keeps system users) -------------
dpkg --purge attituded >/tmp/att-purge.log 2>&1 || { bad "dpkg --purge failed"; cat /tmp/att-purge.log; }
check "dpkg: attituded is gone" "! dpkg-query -W -f='\${Status}' attituded 2>/dev/null | grep -q installed"
left=""
while read -r f; do
  [ -d "$f" ] && [ ! -L "$f" ] && continue   # shared directories (/usr/bin, ...) stay
  [ -e "$f" ] || [ -L "$f" ] && left+=" $f"
done <<<"$list"
for d in /etc/attituded /var/lib/attituded /run/attituded /usr/share/doc/attituded /usr/share/attituded \
         /usr/lib/python3/dist-packages/attituded_client \
         /etc/systemd/system/multi-user.target.wants/attituded.service; do
  [ -e "$d" ] && left+=" $d"
done
check "purge leaves no file, config, state or runtime directory${left:+ (left:$left)}" "[ -z \"\$left\" ]"
if [ -z "$user_before" ]; then
  check "purge keeps the system user attituded (Debian policy; remove with deluser --system)" \
    "getent passwd attituded >/dev/null"
fi
[ $fail -eq 0 ] && echo "install_test.sh: all checks passed" || echo "install_test.sh: FAILED"
exit $fail
