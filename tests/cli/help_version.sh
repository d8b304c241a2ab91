#!/usr/bin/env bash
# vrcm --help lists the commands and exits 0; --version prints the version; an unknown
# command exits 2 with one message on stderr and nothing on stdout.
set -u
vrcm="$1"
fail() { echo "FAIL: $*" >&2; exit 1; }

out=$("$vrcm" --help) || fail "--help exited $?"
grep -q "Usage: vrcm <command>" <<<"$out" || fail "--help has no usage line"
out=$("$vrcm" --version) || fail "--version exited $?"
grep -Eq "^vrcm [0-9]+\.[0-9]+\.[0-9]+$" <<<"$out" || fail "--version printed '$out'"

stdout=$("$vrcm" no-such-command 2>/tmp/vrcm-help-err.$$); rc=$?
err=$(cat /tmp/vrcm-help-err.$$); rm -f /tmp/vrcm-help-err.$$
[ "$rc" -eq 2 ] || fail "unknown command exited $rc, expected 2"
[ -z "$stdout" ] || fail "unknown command wrote to stdout: $stdout"
grep -q "unknown command 'no-such-command'" <<<"$err" || fail "message was '$err'"
echo "help_version: ok"
