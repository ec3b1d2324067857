# A tiny window model that trains in CI in well under a minute on 2 threads (tests: test_train).
model: window
n_layer: 2
n_head: 2
n_embd: 32
block_size: 25
window_stride: 5
epochs: 15
batch_size: 32
lr: 3e-3
min_lr: 3e-4
warmup_fraction: 0.05
weight_decay: 0.01
beta1: 0.9
beta2: 0.95
grad_clip: 1.0
seed: 1
threads: 2
