# The paper's Kinematics Transformer (section V): N = 25-step windows, d = 128, 12 layers, 8 heads, learned
# absolute positions; 200 epochs at batch 64. Optimiser: AdamW with a cosine schedule after a short warm-up.
model: window
n_layer: 12
n_head: 8
n_embd: 128
block_size: 25
window_stride: 25
epochs: 200
batch_size: 64
lr: 3e-4
min_lr: 3e-5
warmup_fraction: 0.02
weight_decay: 0.1
beta1: 0.9
beta2: 0.95
grad_clip: 1.0
seed: 1
threads: 2
