"""The policy of a packaged agent: its checkpoint, checked against its manifest, playing greedily by default."""

from __future__ import annotations

from beclone.fsutil import file_sha256
from beclone.learn.policy import CheckpointPolicy
from beclone.policy import PolicyError
from beclone.trained import MODEL, AgentError, agent_folder, read_manifest


class TrainedAgent(CheckpointPolicy):
    """A packaged agent; each agent is a subclass made by :func:`beclone.trained.agent_class`."""

    agent_name: str = ""
    #: the folder of agents it comes from (None: the package's)
    agent_root: str | None = None

    def __init__(self, greedy: bool = True, masking: bool = True, seed: int | None = None):
        if not self.agent_name:
            raise PolicyError("TrainedAgent is the base of the packaged agents; play one of them by name")
        try:
            folder = agent_folder(self.agent_name, self.agent_root)
            self.manifest = read_manifest(folder)
        except AgentError as e:
            raise PolicyError(str(e)) from None
        model = folder / MODEL
        want = self.manifest.get("model_sha256")
        if not model.is_file():
            raise PolicyError(f"agent {self.agent_name}: {model} is missing")
        if want != file_sha256(model):
            raise PolicyError(f"agent {self.agent_name}: {model} does not match field 'model_sha256' of its manifest")
        super().__init__(str(model), greedy=greedy, masking=masking, seed=seed)
        self.name = self.agent_name
