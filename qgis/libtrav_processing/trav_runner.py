"""Finding and running the trav executable for the algorithms.

One place for: where trav is (the setting, $TRAV_EXECUTABLE, the repository's
bin/trav next to this plugin, trav on PATH), running it with its progress
lines forwarded to a QgsProcessingFeedback, stopping it when the user cancels
(SIGTERM: trav removes its temporaries and leaves no output), and turning a
failure into a QgsProcessingException carrying trav's own message.
"""

import os
import queue
import re
import shlex
import shutil
import subprocess
import threading

from qgis.core import QgsProcessingException, QgsSettings

# Settings > Options > Processing > Providers > libtrav stores it here
# (ProcessingConfig keeps every provider setting under this group).
SETTING_KEY = "Processing/Configuration/TRAV_EXECUTABLE"
ENV_VAR = "TRAV_EXECUTABLE"

PLUGIN_DIR = os.path.dirname(os.path.realpath(__file__))
# <repo>/qgis/libtrav_processing -> <repo>; realpath: the plugin may be a
# symlink in the QGIS profile's python/plugins folder
REPO_DIR = os.path.dirname(os.path.dirname(PLUGIN_DIR))
STYLES_DIR = os.path.join(PLUGIN_DIR, "styles")

# "trav sweep:  69%, 2736 points/s, ETA 0m04s" (progress lines when stderr is
# not a terminal)
_PERCENT = re.compile(r"^trav[\w ]*:\s+(\d+(?:\.\d+)?)%")
_ERROR = re.compile(r"^trav[\w ]*: error: ")


def setting_executable():
    value = QgsSettings().value(SETTING_KEY, "")
    return str(value).strip() if value else ""


def candidates():
    """Where trav is looked for, in order: (what, path or None)."""
    out = [("setting " + SETTING_KEY, setting_executable() or None),
           ("$" + ENV_VAR, os.environ.get(ENV_VAR, "").strip() or None),
           ("the repository's bin/trav", os.path.join(REPO_DIR, "bin", "trav")),
           ("trav on PATH", shutil.which("trav"))]
    return out


def trav_executable():
    """The trav program to run; QgsProcessingException when there is none.

    A setting or $TRAV_EXECUTABLE that names no executable file is an error,
    not silently skipped."""
    tried = []
    for what, path in candidates():
        if not path:
            tried.append(what + ": not set" if what.startswith(("setting", "$")) else what + ": none")
            continue
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return path
        if what.startswith(("setting", "$")):
            raise QgsProcessingException(
                "{} is {!r}, which is not an executable file".format(what, path))
        tried.append("{}: no {}".format(what, path))
    raise QgsProcessingException(
        "trav executable not found (" + "; ".join(tried) + "). Build libtrav (make) or "
        "set the path in Settings > Options > Processing > Providers > libtrav")


def default_weights():
    """The repository's weights/trav-default.trvw next to the plugin, else ''
    (trav then finds its own default: $TRAV_WEIGHTS, the installed share/)."""
    p = os.path.join(REPO_DIR, "weights", "trav-default.trvw")
    return p if os.path.isfile(p) else ""


def _reader(stream, tag, q):
    try:
        for line in iter(stream.readline, ""):
            q.put((tag, line.rstrip("\r\n")))
    finally:
        q.put((tag, None))


def _push_warning(feedback, text):
    push = getattr(feedback, "pushWarning", None) or feedback.reportError
    push(text)


def run_trav(args, feedback, what=None):
    """Run trav with ARGS (a list, without the program); return its stdout lines.

    stderr: percentages become feedback.setProgress, "trav ...: error: ..." lines
    are collected for the exception, warnings pushed as warnings, the rest as
    information; stdout is pushed as console output.  A cancel terminates trav
    (SIGTERM, then SIGKILL after 10 s) and raises."""
    exe = trav_executable()
    cmd = [exe] + [str(a) for a in args]
    what = what or "trav " + str(args[0])
    feedback.pushCommandInfo(" ".join(shlex.quote(c) for c in cmd))
    try:
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, errors="replace",
                                bufsize=1)
    except OSError as e:
        raise QgsProcessingException("cannot run {}: {}".format(exe, e))
    q = queue.Queue()
    threads = [threading.Thread(target=_reader, args=(proc.stdout, "out", q), daemon=True),
               threading.Thread(target=_reader, args=(proc.stderr, "err", q), daemon=True)]
    for t in threads:
        t.start()
    open_streams = 2
    stdout, errors, tail = [], [], []
    cancelled = False
    # every feedback call stays on this thread (the readers only queue lines)
    while open_streams:
        if not cancelled and feedback.isCanceled():
            cancelled = True
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
        try:
            tag, line = q.get(timeout=0.1)
        except queue.Empty:
            continue
        if line is None:
            open_streams -= 1
            continue
        if tag == "out":
            stdout.append(line)
            feedback.pushConsoleInfo(line)
            continue
        m = _PERCENT.match(line)
        if m:
            feedback.setProgress(min(100.0, float(m.group(1))))
            continue
        if not line.strip():
            continue
        tail = (tail + [line])[-20:]
        if _ERROR.match(line):
            errors.append(line)
            feedback.reportError(line)
        elif "warning" in line.lower():
            _push_warning(feedback, line)
        else:
            feedback.pushInfo(line)
    rc = proc.wait()
    for t in threads:
        t.join(1)
    proc.stdout.close()
    proc.stderr.close()
    if cancelled:
        raise QgsProcessingException(
            "Cancelled: {} was stopped (it leaves no partial output)".format(what))
    if rc != 0:
        msg = "\n".join(errors or tail) or "no message"
        raise QgsProcessingException("{} failed (exit status {}): {}".format(what, rc, msg))
    feedback.setProgress(100)
    return stdout
