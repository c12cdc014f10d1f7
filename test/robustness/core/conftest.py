"""The robustness corpus, core half: run on the source tree (or the built devel space, which adds
the generated messages), with the unit tests' helpers importable."""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
DEVEL = os.path.join(ROOT, "build", "ws", "devel", "lib", "python3", "dist-packages")
first = DEVEL if os.path.isdir(os.path.join(DEVEL, "rosplan_multirobot")) else os.path.join(ROOT, "src")
for p in (os.path.dirname(HERE), first):
    if p not in sys.path:
        sys.path.insert(0, p)
