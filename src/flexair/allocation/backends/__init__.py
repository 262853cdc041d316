"""QP back-ends behind one interface: exact active-set (daqp), ADMM (osqp), closed form (fast)."""
