"""Facts about operating-system processes that several layers need (imports nothing of the package)."""
from __future__ import annotations

import os


def alive(pid: int) -> bool:
    """Does process ``pid`` exist (another user's process counts as alive)?"""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
