"""How the workspace's Python tools (kt_inverse's kt_make_model, kt_cosserat_sim's make_calibration_samples) write
their files: the rules of the C++ tools' writer, tools/output_file.hpp (docs/tools.md), so that no tool destroys a
file by accident.

- A target that is a symbolic link (dangling or not) is refused even with force: writing through it would change a
  file the user did not name, replacing it would turn their link into a file.
- A target that is not a regular file (a device, a FIFO, a folder, a socket) is refused even with force.
- A target that is one of the tool's inputs, or another of its outputs (the same inode after following links, or
  the same path for files that do not exist), is refused even with force.
- An existing regular file is replaced only with force.
- The content goes to a temporary file of a unique name in the target's folder (tempfile.mkstemp: created anew,
  never through a file or link already there), synced, then moved onto the target: without force by os.link, which
  fails if the target appeared meanwhile, with force by os.replace. An exception (a failed write, a signal's) on the
  way removes the temporary and leaves the target as it was.

output_problem() is the check alone, for a tool to call on all its outputs before it starts its work; write_file()
makes it again. CPython ignores SIGXFSZ already, so exceeding `ulimit -f` is an OSError (EFBIG), as in the C++ writer.
"""

import errno
import os
import shutil
import stat
import tempfile


class Refused(Exception):
    """A target the writer will not write; the message says why, nothing was written."""


def _file_kind(mode):
    for test, kind in ((stat.S_ISDIR, 'a directory'), (stat.S_ISCHR, 'a character device'),
                       (stat.S_ISBLK, 'a block device'), (stat.S_ISFIFO, 'a FIFO'), (stat.S_ISSOCK, 'a socket')):
        if test(mode):
            return kind
    return 'not a regular file'


def same_file(a, b):
    """The same file: the same inode (links, hard links, bind mounts) or, for files that do not exist, the same
    path once resolved."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def output_problem(path, force=False, inputs=(), other_outputs=()):
    """Why path must not be written, or None when it may be (the messages of the C++ writer)."""
    if not path:
        return 'no output file name given'
    for source in inputs:
        if source and same_file(path, source):
            return '%s is the input %s; refusing to overwrite it' % (path, source)
    for other in other_outputs:
        if other and same_file(path, other):
            return 'the outputs %s and %s are the same file; give each output its own file' % (path, other)
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return None
    except OSError as e:
        return 'cannot access %s: %s' % (path, e.strerror)
    if stat.S_ISLNK(mode):
        return '%s is a symbolic link; refusing to write through it or replace it (name the file itself)' % path
    if not stat.S_ISREG(mode):
        return '%s is %s, not a regular file; refusing to replace it' % (path, _file_kind(mode))
    if not force:
        return '%s exists (use --force to replace it)' % path
    return None


def _publish(temporary, path, force, inputs, other_outputs):
    if force:
        os.replace(temporary, path)
        return
    try:
        os.link(temporary, path)
    except FileExistsError:
        raise Refused('%s appeared while writing (use --force to replace it)' % path)
    except OSError as e:
        if e.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV):
            raise
        problem = output_problem(path, force, inputs, other_outputs)  # no hard links here: a last check
        if problem:
            raise Refused(problem)
        os.replace(temporary, path)
        return
    os.unlink(temporary)


def write_file(path, fill, force=False, inputs=(), other_outputs=()):
    """Writes path: fill(f) writes the whole content to f, a binary file open on the temporary. Raises Refused
    (output_problem's reason) or the OSError of a failed write (its filename path when the system named none),
    after removing the temporary."""
    problem = output_problem(path, force, inputs, other_outputs)
    if problem:
        raise Refused(problem)
    folder, name = os.path.split(path)
    fd, temporary = tempfile.mkstemp(dir=folder or '.', prefix='.%s.tmp.' % name)
    try:
        with os.fdopen(fd, 'wb') as f:
            umask = os.umask(0)  # read by setting it
            os.umask(umask)
            os.fchmod(f.fileno(), 0o666 & ~umask)  # mkstemp's 0600 would make the file private
            fill(f)
            f.flush()
            os.fsync(f.fileno())
        _publish(temporary, path, force, inputs, other_outputs)
    except BaseException as e:
        if os.path.lexists(temporary):  # gone once published (a signal may come just after)
            os.unlink(temporary)
        if isinstance(e, OSError) and e.filename is None:
            e.filename = path  # a failed write() names no file
        raise


def write_text(path, text, **target):
    """write_file of text (UTF-8); target: force, inputs, other_outputs."""
    write_file(path, lambda f: f.write(text.encode()), **target)


def copy_file(source, path, **target):
    """write_file of source's bytes; source is an input of the write."""
    target['inputs'] = tuple(target.get('inputs', ())) + (source,)
    with open(source, 'rb') as f:
        write_file(path, lambda out: shutil.copyfileobj(f, out), **target)
