"""``python -m sb3_ranch.zoo train|enjoy|optimize [rl_zoo3 options]``."""

from sb3_ranch.zoo.cli import main

raise SystemExit(main())
