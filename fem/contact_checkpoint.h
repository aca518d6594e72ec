// What the load stepper (load_stepper.h) restores after a failed sub-step
// of a frictionless FE contact cell: the displacements and the contact
// multipliers (contact_set.h).  Written once for the pair contact cell
// and the multi-contact cell; the FE crystal's checkpoint also holds the
// plane-stress state.
#pragma once

#include "fem/contact_set.h"

#include <deal.II/lac/vector.h>

namespace softcrystal
{
  struct ContactCheckpoint
  {
    dealii::Vector<double> solution;
    ContactSet::State      contact;

    static ContactCheckpoint of(const dealii::Vector<double> &u, const ContactSet &contact)
    {
      return {u, contact.state()};
    }
    void restore_into(dealii::Vector<double> &u, ContactSet &contact) const
    {
      u = solution;
      contact.restore(this->contact);
    }
  };
} // namespace softcrystal
