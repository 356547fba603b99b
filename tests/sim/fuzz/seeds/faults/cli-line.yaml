7:overheat,voltage@3+1.5
all: {drop: 0.2}
events:
  - {at: 1, servo: 3, error: 0x24}
