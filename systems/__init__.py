"""esec_drake: action prediction with Enriched Semantic Event Chains, in Drake.

One subpackage per concept of the paper (Wörgötter et al., *Action Prediction in Humans
and Robots*):

    event_chain   relations (T/N, SSR, DSR), the accumulator that builds the ESEC,
                  similarity, the Figure-1 text table, the chain's port types
    perception    camera front-end, depth segmentation, geometry oracle, tracks files
    prediction    template libraries, the predictor, calibration, the oracle limit
    block_world   the ten block-world actions of the paper's VR study
    robot         DMPs, IK + toppra timing, the hand, grasp welds, the DMP source
    game          the two-agent timing rule, the Sequencer, the observation gate
    study         the block-world study: chain cache, metrics, reports, plots
    diagrams      Diagram builders from typed scenarios
    cli           the ``esec`` command line
"""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("esec-drake")
except PackageNotFoundError:  # run from a checkout that was never installed
    __version__ = "0+unknown"
