# The paper's FFNN baseline: desired tip (3) -> 256 -> 256 -> 4 (ReLU), every step independent; 50 epochs.
model: ffnn
hidden: 256
epochs: 50
batch_size: 256
lr: 1e-3
min_lr: 1e-5
warmup_fraction: 0.01
weight_decay: 0.0
beta1: 0.9
beta2: 0.999
grad_clip: 0
seed: 1
threads: 2
