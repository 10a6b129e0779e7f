"""The two-agent game: the timing rule (who starts when), the Sequencer that applies it
online, and the observation gate that shows each step's chain its acting hand."""
