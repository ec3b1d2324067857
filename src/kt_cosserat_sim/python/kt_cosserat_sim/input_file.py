"""How the workspace's Python tools (kt_inverse's figure scripts) read an input file: whole, only a regular file of
bounded size, so that a FIFO does not block them, a device (/dev/zero) does not make them read for ever, and a
crafted file does not fill the memory. The counterpart of output_file, the rules they write by."""

import os
import stat


class Refused(Exception):
    """An input the reader will not read; the message says why."""


def read_bytes(path, max_bytes, limit):
    """The bytes of path, refused unless it is a regular file of at most max_bytes; limit says what max_bytes is,
    for the message of a larger file ('PATH: N bytes, more than LIMIT')."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # a FIFO opened without blocking, refused below
    except OSError as e:
        raise Refused('cannot read %s: %s' % (path, e.strerror))
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise Refused('%s is not a regular file' % path)
        if info.st_size > max_bytes:
            raise Refused('%s: %d bytes, more than %s' % (path, info.st_size, limit))
        os.set_blocking(fd, True)
        with os.fdopen(fd, 'rb', closefd=False) as f:
            data = f.read(max_bytes + 1)
    except OSError as e:
        raise Refused('cannot read %s: %s' % (path, e.strerror))
    finally:
        os.close(fd)
    if len(data) > max_bytes:
        raise Refused('%s: grew past %d bytes while read' % (path, max_bytes))
    return data
