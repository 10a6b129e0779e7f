"""The event chain: relations between every pair of objects (T/N, SSR, DSR), the
accumulator that turns them into an ESEC, the paper's similarity, the Figure-1 text
table and the chain's port types."""
