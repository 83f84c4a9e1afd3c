"""tlsim"""
