from sb3_ranch.algos.iddqn.iddqn import IDDQN
from sb3_ranch.algos.iddqn.policies import CnnPolicy, MlpPolicy, MultiInputPolicy

__all__ = ["IDDQN", "CnnPolicy", "MlpPolicy", "MultiInputPolicy"]
