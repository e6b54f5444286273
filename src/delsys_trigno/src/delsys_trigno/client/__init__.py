"""The client of the Trigno Control Utility: command port, data ports, sample accounting and stamps."""
