# Runs pytest inside Blender: blender -b --python run_pytest.py -- TEST_DIR [pytest args]
import sys

import pytest

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", *args]))
