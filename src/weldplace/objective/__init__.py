"""The placement objective S_P (Eq. 21): fast batched kernel, plain reference, problem."""
