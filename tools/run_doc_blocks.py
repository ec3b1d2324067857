#!/usr/bin/python3
"""Runs the shell blocks of a Markdown document in order, as a reader pasting them would, and checks the output
excerpts the document marks. test/test_doc_walkthroughs.py runs README.md's and docs/your_own_limb.md's this way.

Usage: run_doc_blocks.py DOC.md [--repo DIR] [--keep] [--list]

Every fenced block whose language is sh, bash or shell is run, in one bash (errexit on: a command that fails fails
its block) started in the repository root as a reader's would be, with a fresh temporary HOME, with ROS_MASTER_URI on a free port, ROS_HOSTNAME=localhost, ROS_HOME in the
temporary folder. The document's workspace path /work/main becomes --repo, its master port 11471 the free port,
and /root/ in expected output the temporary HOME. HTML comments right before a block steer it (invisible when
rendered; several may precede one block):

  <!-- doc-test: skip: REASON -->        the next shell block is not run (the run says so, with REASON)
  <!-- doc-test: ci: COMMAND -->         the next shell block runs COMMAND instead (e.g. smaller counts; said so)
  <!-- doc-test: timeout: SECONDS -->    bound of the next shell block (default 120 s)
  <!-- doc-test: output -->              every line of the next plain block but "..." is printed by the shell
                                         block before it (each a substring of one output line; a "..." inside a
                                         line stands for any text)
  <!-- doc-test: output of FILE -->      ... is in FILE (relative to the shell's folder; waited for up to 30 s)
  <!-- doc-test: output varies -->       the next plain block is an example whose figures vary; not checked
  <!-- doc-test: expect: REGEX -->       a line of the shell block before it matches REGEX (Python re.search)
  <!-- doc-test: expect in FILE: REGEX -->
  <!-- doc-test: absent: REGEX -->       no line of the shell block before it (or `absent in FILE:` of FILE) matches

At the end nothing the blocks started may still run (the document must stop what it starts); what does is listed,
fails the run and is stopped. Exit status 0 when every block ran, every check passed and nothing was left running.
"""
import argparse
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import uuid

SHELL_LANGUAGES = ('sh', 'bash', 'shell')
DEFAULT_TIMEOUT = 120.0
FILE_WAIT = 30.0
DOC_WORKSPACE = '/work/main'
DOC_PORT = '11471'
DOC_HOME = '/root/'
MARKER = re.compile(r'^\s*<!--\s*doc-test:\s*(.*?)\s*-->\s*$')
FENCE = re.compile(r'^(\s*)(```+|~~~+)\s*([\w+-]*)\s*$')


class Block:
    def __init__(self, line, language, text, markers):
        self.line = line          # 1-based line of the opening fence
        self.language = language
        self.text = text
        self.markers = markers    # the doc-test comments right before it

    @property
    def is_shell(self):
        return self.language in SHELL_LANGUAGES

    def marker(self, name):
        """The argument of the marker `name: ARG` (or '' for a bare `name`), None when absent."""
        for m in self.markers:
            if m == name:
                return ''
            if m.startswith(name + ':'):
                return m[len(name) + 1:].strip()
        return None


def parse_blocks(markdown):
    """The fenced blocks of a Markdown text, each with the doc-test markers of the comment lines before it."""
    blocks, markers = [], []
    lines = markdown.splitlines()
    i = 0
    while i < len(lines):
        marker = MARKER.match(lines[i])
        fence = FENCE.match(lines[i])
        if marker:
            markers.append(marker.group(1))
        elif fence:
            indent, ticks, language = fence.group(1), fence.group(2), fence.group(3)
            body = []
            i += 1
            while i < len(lines) and not re.match(r'^\s*' + re.escape(ticks) + r'\s*$', lines[i]):
                body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i].lstrip())
                i += 1
            blocks.append(Block(i - len(body), language, '\n'.join(body) + '\n', markers))
            markers = []
        elif lines[i].strip():
            markers = []
        i += 1
    return blocks


def free_port():
    with socket.socket() as s:
        s.bind(('localhost', 0))
        return s.getsockname()[1]


def read_text(path):
    with open(path, errors='replace') as f:
        return f.read()


def excerpt_lines(text):
    return [line.strip() for line in text.splitlines() if line.strip() and line.strip() != '...']


def contains_in_order(line, excerpt):
    """Whether `line` holds the parts of `excerpt` between its "..."s, in their order."""
    at = 0
    for part in (p.strip() for p in excerpt.split('...')):
        at = line.find(part, at)
        if at < 0:
            return False
        at += len(part)
    return True


def processes_of_run(run_id, exclude):
    """pid -> command line of every process whose environment carries this run's id (all the blocks started)."""
    found = {}
    for entry in os.listdir('/proc'):
        if not entry.isdigit() or int(entry) in exclude:
            continue
        try:
            with open('/proc/%s/environ' % entry, 'rb') as f:
                if ('KT_DOC_TEST_RUN=' + run_id).encode() not in f.read().split(b'\0'):
                    continue
            with open('/proc/%s/cmdline' % entry, 'rb') as f:
                found[int(entry)] = f.read().replace(b'\0', b' ').decode(errors='replace').strip()
        except OSError:
            continue
    return found


def ignores_sigint(pid):
    # A background command of a non-interactive bash starts with SIGINT ignored.
    try:
        with open('/proc/%d/status' % pid) as f:
            mask = next(line.split()[1] for line in f if line.startswith('SigIgn:'))
        return bool(int(mask, 16) & (1 << (signal.SIGINT - 1)))
    except (OSError, StopIteration):
        return False


def stop_processes(pids):
    """SIGINT (as Ctrl-C; roslaunch then stops its nodes), SIGTERM, SIGKILL, each to what is still there."""
    for sig, grace in ((signal.SIGINT, 20.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        targets = [p for p in pids if not ended(p) and not (sig == signal.SIGINT and ignores_sigint(p))]
        for pid in targets:
            try:
                os.kill(pid, sig)
            except OSError:
                pass
        end = time.monotonic() + grace
        while time.monotonic() < end and not all(ended(p) for p in targets):
            time.sleep(0.2)


def ended(pid):
    """Whether the process is gone or a zombie."""
    try:
        with open('/proc/%d/stat' % pid) as f:
            return f.read().rsplit(')', 1)[1].split()[0] == 'Z'
    except OSError:
        return True


class Run:
    """One document's blocks in one bash, in a temporary folder; `report` collects what happened, line by line."""

    def __init__(self, doc, repo, keep=False, log=print, file_wait=FILE_WAIT):
        self.doc = doc
        self.file_wait = file_wait
        self.repo = os.path.abspath(repo)
        self.keep = keep
        self.log = log
        self.failures = []
        self.skipped = []

    def substitute(self, text, home):
        return text.replace(DOC_WORKSPACE, self.repo).replace(DOC_PORT, str(self.port)).replace(DOC_HOME, home + '/')

    def run(self):
        blocks = parse_blocks(read_text(self.doc))
        self.tmp = tempfile.mkdtemp(prefix='kt_doc_test.')
        home = os.path.join(self.tmp, 'home')
        control = os.path.join(self.tmp, 'control')
        os.makedirs(home)
        os.makedirs(control)
        self.port = free_port()
        run_id = uuid.uuid4().hex
        env = {k: v for k, v in os.environ.items() if not k.startswith('ROS_') or k == 'ROS_PACKAGE_PATH'}
        env.update(HOME=home, KT_DOC_TEST_RUN=run_id, ROS_MASTER_URI='http://localhost:%d' % self.port,
                   ROS_HOSTNAME='localhost', ROS_HOME=os.path.join(self.tmp, 'ros_home'), PWD=self.repo)
        with open(os.path.join(control, 'shell.log'), 'w') as shell_log:
            shell = subprocess.Popen(['bash', '--noprofile', '--norc'], stdin=subprocess.PIPE, cwd=self.repo, env=env,
                                     stdout=shell_log, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        shell.stdin.write('set -e\n')
        shell.stdin.flush()
        self.log('%s: %d blocks, in %s, master port %d' % (self.doc, len(blocks), self.tmp, self.port))
        try:
            self.check_shell_markers(blocks)
            last_output, cwd = '', self.repo
            for n, block in enumerate(blocks if not self.failures else []):
                where = '%s:%d' % (os.path.basename(self.doc), block.line)
                if block.is_shell:
                    reason = block.marker('skip')
                    if reason is not None:
                        self.skipped.append('%s skipped: %s' % (where, reason))
                        self.log('  %s: skipped (%s)' % (where, reason))
                        last_output = None
                        continue
                    text = block.text
                    instead = block.marker('ci')
                    if instead is not None:
                        text = instead + '\n'
                        self.skipped.append('%s ran instead: %s' % (where, instead))
                        self.log('  %s: runs instead: %s' % (where, instead))
                    timeout = float(block.marker('timeout') or DEFAULT_TIMEOUT)
                    ok, last_output, cwd = self.run_block(shell, n, self.substitute(text, home), timeout, control,
                                                          where)
                    if not ok:
                        break
                elif last_output is not None:
                    self.check_output(block, last_output, cwd, where, home)
        finally:
            shell.stdin.close()
            try:
                shell.wait(timeout=0 if self.failures else 10)
            except subprocess.TimeoutExpired:
                shell.kill()
                shell.wait()
            left = processes_of_run(run_id, exclude={os.getpid()})
            if left and not self.failures:
                self.failures.append('left running after the last block (the document must stop what it starts): '
                                     + '; '.join('%d %s' % (p, c[:120]) for p, c in sorted(left.items())))
            stop_processes(list(left))
            if self.keep or self.failures:
                self.log('  files kept in %s' % self.tmp)
            else:
                shutil.rmtree(self.tmp, ignore_errors=True)
        for failure in self.failures:
            self.log('FAILED: ' + failure)
        return not self.failures

    def run_block(self, shell, n, text, timeout, control, where):
        script = os.path.join(control, 'block%02d.sh' % n)
        out = os.path.join(control, 'block%02d.out' % n)
        rc_file = os.path.join(control, 'block%02d.rc' % n)
        with open(script, 'w') as f:
            f.write(text)
        # stdin from /dev/null: a command that reads it must not eat the next blocks.
        shell.stdin.write('source %s > %s 2>&1 < /dev/null; echo "$? $PWD" > %s.tmp; mv %s.tmp %s\n'
                          % (script, out, rc_file, rc_file, rc_file))
        shell.stdin.flush()
        start = time.monotonic()
        while not os.path.exists(rc_file) and shell.poll() is None and time.monotonic() - start < timeout:
            time.sleep(0.1)
        elapsed = time.monotonic() - start
        output = read_text(out) if os.path.exists(out) else ''
        if os.path.exists(rc_file):
            rc, cwd = read_text(rc_file).rstrip('\n').split(' ', 1)
            self.log('  %s: ran in %.1f s' % (where, elapsed))
            if rc == '0':
                return True, output, cwd
            reason = 'exit status %s' % rc
        elif shell.poll() is not None:
            reason = 'a command failed (exit status %d)' % shell.returncode
        else:
            reason = 'did not end within %.0f s' % timeout
        self.failures.append('%s: %s; its commands:\n%s\nits output (the end):\n%s' % (where, reason, text.rstrip(),
                                                                                       output[-3000:]))
        return False, output, None

    def check_output(self, block, output, cwd, where, home):
        for m in block.markers:
            lines = re.match(r'output(?: of (\S+))?$', m)
            regex = re.match(r'(expect|absent)(?: in (\S+))?:\s*(.+)$', m)
            if lines:
                self.check_lines(excerpt_lines(self.substitute(block.text, home)), output, lines.group(1), cwd, where)
            elif regex and regex.group(1) == 'expect':
                self.check_regex(regex.group(3), output, regex.group(2), cwd, where)
            elif regex:
                self.check_absent(regex.group(3), output, regex.group(2), cwd, where)
            elif m != 'output varies':
                self.failures.append('%s: unknown marker "%s"' % (where, m))

    def check_shell_markers(self, blocks):
        # A misspelt marker, or an output marker before a shell block, would silently change nothing.
        for block in blocks:
            for m in block.markers if block.is_shell else []:
                if not re.match(r'(skip|ci|timeout):', m):
                    self.failures.append('%s:%d: marker "%s" does not apply to a shell block'
                                         % (os.path.basename(self.doc), block.line, m))

    def text_of(self, output, source, cwd):
        if source is None:
            return output
        path = os.path.join(cwd, source)
        return read_text(path) if os.path.exists(path) else ''

    def check_lines(self, wanted, output, source, cwd, where):
        end = time.monotonic() + (self.file_wait if source else 0)
        while True:
            lines = [line.strip() for line in self.text_of(output, source, cwd).splitlines()]
            missing = [w for w in wanted if not any(contains_in_order(line, w) for line in lines)]
            if not missing or time.monotonic() >= end:
                break
            time.sleep(0.5)
        for w in missing:
            self.failures.append('%s: expected output line missing%s: %s' % (where, ' in ' + source if source else '',
                                                                             w))

    def check_absent(self, pattern, output, source, cwd, where):
        found = [line for line in self.text_of(output, source, cwd).splitlines() if re.search(pattern, line)]
        if found:
            self.failures.append('%s: a line%s matches /%s/: %s' % (where, ' in ' + source if source else '', pattern,
                                                                    found[0]))

    def check_regex(self, pattern, output, source, cwd, where):
        end = time.monotonic() + (self.file_wait if source else 0)
        while not any(re.search(pattern, line) for line in self.text_of(output, source, cwd).splitlines()):
            if time.monotonic() >= end:
                self.failures.append('%s: no output line%s matches /%s/' % (where, ' in ' + source if source else '',
                                                                            pattern))
                return
            time.sleep(0.5)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('doc')
    parser.add_argument('--repo', default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        help='the built workspace that replaces the document\'s /work/main (default: this one)')
    parser.add_argument('--keep', action='store_true', help='keep the temporary folder')
    parser.add_argument('--list', action='store_true', help='list the blocks and their markers, run nothing')
    args = parser.parse_args()
    if args.list:
        for b in parse_blocks(read_text(args.doc)):
            print('%4d %-6s %s' % (b.line, b.language or '-', '; '.join(b.markers)))
        return 0
    return 0 if Run(args.doc, args.repo, args.keep).run() else 1


if __name__ == '__main__':
    sys.exit(main())
