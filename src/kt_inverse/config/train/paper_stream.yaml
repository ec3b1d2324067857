# KT-stream: the paper's decoder (d = 128, 12 layers, 8 heads) with ALiBi and a banded causal mask of width 25,
# trained on whole episodes (seq_len = 0: all 199 transitions of an episode in one sequence).
model: stream
n_layer: 12
n_head: 8
n_embd: 128
block_size: 25
seq_len: 0
epochs: 200
batch_size: 8
lr: 3e-4
min_lr: 3e-5
warmup_fraction: 0.02
weight_decay: 0.1
beta1: 0.9
beta2: 0.95
grad_clip: 1.0
seed: 1
threads: 2
