"""The block-world study: variants, the chain cache keyed on its inputs, per-trial
metrics and summaries, text reports and plots."""
