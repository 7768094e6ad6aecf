import sys

from wristshock.cli import main

sys.exit(main())
