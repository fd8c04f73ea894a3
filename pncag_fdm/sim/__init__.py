"""The loop: its seams (the protocols the ownship model and the information source meet), the information sources
(truth, sensors and tracker), the fixed-step loop, the continuous law, the result.
"""
