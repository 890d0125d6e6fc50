"""The DDS domain lock every Holdfast run holds (common/transport/domain.h):
/tmp/holdfast-domain-N.lock under flock, so that the benches and the netns
rig never share a domain with a sil run or a test on this machine."""
import fcntl
import os
import random


def reserve(low=1, high=200):
    """A free domain and the open lock file that holds it: (domain, fd).
    Close fd to release it (a sil given --domain takes the lock itself)."""
    for _ in range(400):
        d = random.randint(low, high)
        fd = os.open("/tmp/holdfast-domain-%d.lock" % d, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return d, fd
        except OSError:
            os.close(fd)
    raise RuntimeError("no free DDS domain in %d..%d" % (low, high))
