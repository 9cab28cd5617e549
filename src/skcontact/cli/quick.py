"""What every command's ``--quick`` runs on: a few recordings, epochs or trials."""

#: Printed by every command run with ``--quick``.
QUICK_NOTE = (
    "note: --quick checks that the installation works (a few recordings, epochs or trials): "
    "its scores and times say nothing about the method"
)
#: Recordings of each class that ``--quick`` keeps, in every command.
QUICK_RECORDINGS_PER_CLASS = 3
#: Most training epochs of a ``--quick`` fit.
QUICK_EPOCHS = 2


def quick_subset(contacts, seed: int = 0):
    """The contacts of :data:`QUICK_RECORDINGS_PER_CLASS` recordings of each class: what
    every command's ``--quick`` runs on (a :class:`~skcontact.datasets.ContactSet`)."""
    return contacts.sample_recordings(QUICK_RECORDINGS_PER_CLASS, random_state=seed)
