"""mpdrake.experiments"""
