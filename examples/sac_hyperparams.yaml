# Hyper-parameters for `mission train --hyperparams examples/sac_hyperparams.yaml` (RL Zoo style: one
# mapping of the agent's fields; every key is a controllers.sac field, validated like the scenario).
# These are Table S1's values (the defaults), written out as a starting point.
learning_rate: 3.0e-4
batch_size: 128
gamma: 0.0003
buffer_size: 300000
learning_starts: 1000
hidden_units: 256
