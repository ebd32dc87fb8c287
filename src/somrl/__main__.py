import sys

from somrl.cli import main

sys.exit(main())
