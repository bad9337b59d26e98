# A folder the program under test cannot write into, also when the tests run as root (as CI does: root
# writes into a chmod 555 folder, so chmod alone tests nothing there). Source this file, then:
#   readonly_setup DIR BIN   makes DIR read-only for commands run through readonly_run: chmod 555 for a
#                            user who is not root; as root, DIR bind-mounted read-only on itself in a private
#                            mount namespace (unshare -m), else BIN run as user nobody (setpriv). Each way is
#                            probed (a write into DIR must fail). Returns 0 and sets READONLY_HOW, or 1 with
#                            the reason in READONLY_WHY when no way works here.
#   readonly_run CMD...      runs CMD (its exit status passed on) with DIR read-only.
# The caller reports a return of 1 as "SKIP: <check>: $READONLY_WHY"; it never passes the check silently.

READONLY_HOW=""
READONLY_WHY=""
_ro_dir=""

_ro_mount() {  # _ro_mount DIR CMD...: CMD in a mount namespace where DIR is read-only
  unshare -m sh -c 'mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" || exit 125; shift; exec "$@"' \
    sh "$@"
}
_ro_nobody() { setpriv --reuid=nobody --regid=nogroup --clear-groups "$@"; }
_ro_probe='! (: >"$1/.readonly-probe") 2>/dev/null'  # a shell command: exit 0 when a write into $1 fails

readonly_setup() {
  _ro_dir=$(cd "$1" && pwd)
  local bin="$2"
  chmod 555 "$_ro_dir"
  if [ "$(id -u)" -ne 0 ]; then
    if bash -c "$_ro_probe" bash "$_ro_dir"; then READONLY_HOW="chmod 555"; return 0; fi
    rm -f "$_ro_dir/.readonly-probe"
    READONLY_WHY="this user writes into a chmod 555 folder"
    return 1
  fi
  if command -v unshare >/dev/null && _ro_mount "$_ro_dir" bash -c "$_ro_probe" bash "$_ro_dir" 2>/dev/null; then
    READONLY_HOW="read-only bind mount (unshare -m)"
    return 0
  fi
  rm -f "$_ro_dir/.readonly-probe"
  if command -v setpriv >/dev/null &&
    _ro_nobody bash -c "$_ro_probe"' && [ -x "$2" ] && cd "$3"' bash "$_ro_dir" "$bin" "$PWD" 2>/dev/null; then
    READONLY_HOW="user nobody (setpriv)"
    return 0
  fi
  rm -f "$_ro_dir/.readonly-probe"
  READONLY_WHY="running as root, and neither a read-only bind mount (unshare -m) nor user nobody (setpriv) works here"
  return 1
}

readonly_run() {
  case "$READONLY_HOW" in
    "chmod 555") "$@" ;;
    "read-only bind mount (unshare -m)") _ro_mount "$_ro_dir" "$@" ;;
    "user nobody (setpriv)") _ro_nobody "$@" ;;
    *) echo "readonly_run: readonly_setup did not succeed" >&2; return 125 ;;
  esac
}
