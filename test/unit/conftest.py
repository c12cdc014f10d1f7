"""Unit tests run on the source tree. When the catkin workspace is built, its devel package comes
first (it extends itself to src/ and adds the generated msg/srv); otherwise src/ alone."""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DEVEL = os.path.join(ROOT, "build", "ws", "devel", "lib", "python3", "dist-packages")
first = DEVEL if os.path.isdir(os.path.join(DEVEL, "rosplan_multirobot")) else os.path.join(ROOT, "src")
for p in (HERE, first):
    if p not in sys.path:
        sys.path.insert(0, p)
