"""The paper's human experiment, run again in a browser: stimuli from the block world,
a web application that shows them and stores every answer in SQLite, simulated
participants that go through the real page, and the analysis that draws the paper's
human figures (2A-C, 3A-B) from the answers."""
