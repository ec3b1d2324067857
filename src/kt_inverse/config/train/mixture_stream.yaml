# KT-stream on the trajectory mixture (kt_dataset --mode mixture): the paper's decoder as in
# paper_stream.yaml, with the schedule of the shipped kt_stream (batch 4 episodes, lr 1e-3 -> 1e-4, 5 % warm-up) and
# 14 epochs (the test loss is flat after about 8). kt_stream_mixture.ktw was trained with it; kt_stream_mixture_mu02
# with --set epochs=10 (models/README.md).
model: stream
n_layer: 12
n_head: 8
n_embd: 128
block_size: 25
seq_len: 0
epochs: 14
batch_size: 4
lr: 1e-3
min_lr: 1e-4
warmup_fraction: 0.05
weight_decay: 0.1
beta1: 0.9
beta2: 0.95
grad_clip: 1.0
seed: 1
threads: 1
