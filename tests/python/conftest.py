import sys
from pathlib import Path

# scenario scripts are importable by the tests
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scenarios"))
