"""What a flight is judged by: the metrics of one run, the statistics of many, and the row schema a campaign
stores them in.
"""
