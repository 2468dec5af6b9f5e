import sys

from beclone.cli import main

sys.exit(main())
